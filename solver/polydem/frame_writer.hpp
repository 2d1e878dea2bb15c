// Writes the VTU frames and the .pvd collection that ParaView opens as a time series. Array names and
// meanings are fixed in output_contract.hpp. Files are staged and renamed into place (atomic_file.hpp);
// a failed write throws OutputError and leaves the earlier frames and run.pvd as they were.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "polydem/solver.hpp"

namespace polydem {

class FrameWriter {
 public:
  explicit FrameWriter(std::filesystem::path directory);
  // Writes particles_NNNNNN.vtu and walls_NNNNNN.vtu for the solver's current state and rewrites run.pvd,
  // particles.pvd and walls.pvd.
  void write(const Solver& solver);
  int frames_written() const { return static_cast<int>(times_.size()); }
  const std::vector<double>& times() const { return times_; }
  // A resumed run: the collections list exactly these frames again (rewritten, run.pvd last), and the
  // frame files of any later index (written after the checkpoint by the run that stopped) are removed,
  // so the next write() continues the series with no gap and no duplicate.
  void resume(std::vector<double> times);

  static std::string frame_name(std::string_view prefix, int index);
  enum class Parts { kBoth, kParticles, kWalls };
  // A collection listing frames 0 .. times.size() - 1 at these times: run.pvd (kBoth: particles part 0,
  // walls part 1), or one part alone (as part 0).
  static std::string collection_text(const std::vector<double>& times, Parts parts);

  // The one-part collections written beside run.pvd, for ParaView.
  static constexpr std::string_view kParticlesPvdName = "particles.pvd";
  static constexpr std::string_view kWallsPvdName = "walls.pvd";

 private:
  class Collections;
  std::filesystem::path directory_;
  std::vector<double> times_;
};

// The two halves of write(), exposed for tests and tools.
void write_particles_vtu(const std::filesystem::path& path, const Solver& solver);
void write_walls_vtu(const std::filesystem::path& path, const Solver& solver);

}  // namespace polydem
