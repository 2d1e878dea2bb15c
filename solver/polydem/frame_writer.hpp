// Writes the VTU frames and the .pvd collection that ParaView opens as a time series. Array names and
// meanings are fixed in output_contract.hpp. Files go through write_atomically.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "polydem/solver.hpp"

namespace polydem {

class FrameWriter {
 public:
  explicit FrameWriter(std::filesystem::path directory);
  // Writes particles_NNNNNN.vtu and walls_NNNNNN.vtu for the solver's current state and rewrites run.pvd.
  void write(const Solver& solver);
  int frames_written() const { return static_cast<int>(times_.size()); }

  static std::string frame_name(std::string_view prefix, int index);

 private:
  std::filesystem::path directory_;
  std::vector<double> times_;
};

// The two halves of write(), exposed for tests and tools.
void write_particles_vtu(const std::filesystem::path& path, const Solver& solver);
void write_walls_vtu(const std::filesystem::path& path, const Solver& solver);

}  // namespace polydem
