// Run directories with full particle frames (centre and velocity in three components), written with
// VTK's own XML writer the way the solver's contract says, for the analyses that read body positions:
// zones and heap. A body's values are repeated on each of its points, as for a cluster's sub-spheres.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace polydem::test {

struct DiskBody {
  std::int64_t id = 0;
  std::array<double, 3> center{};
  std::array<double, 3> velocity{};
  int points = 1;                  // sub-spheres, body values repeated on each
  double mass = 0.01;              // kg
  double bounding_radius = 0.005;  // m
};

// One particles_NNNNNN.vtu at `time` with the field data of output_contract.hpp (the orifice plane at
// z = 0, an initial mass of 1 kg, the orifice fully open at gate_open_end).
void write_disk_frame(const std::filesystem::path& file, double time, const std::vector<DiskBody>& bodies,
                      double gate_open_end);

// Frames at t = 0, 0.05, ..., the same bodies in each (none from frame empty_from on), and run.pvd.
void write_disk_frames(const std::filesystem::path& dir, int frame_count, const std::vector<DiskBody>& bodies,
                       double gate_open_end, int empty_from = -1);

// run.json in the solver's format before run_json_version (every scene value as text): a flat design-1
// hopper 0.4 x 0.2 x 1 m with a 0.15 m orifice, shape cls1, the gate fully open at gate_open_end; each
// of `set` replaces or adds a scene value, and a key named in `omit` is left out.
struct DiskRunJson {
  double gate_open_end = 0.2;  // s
  std::string status = "finished";
  std::vector<std::pair<std::string, std::string>> set;
  std::string omit;
};
void write_disk_run_json(const std::filesystem::path& dir, const DiskRunJson& json);

// An archived run in `dir` (archived_run.hpp) made from the run in `live`: its run.json, a one-frame
// hopper_mass.csv, and an archive.json with a passing check and the given zones and heap rows (null:
// none).
void write_disk_archive(const std::filesystem::path& live, const std::filesystem::path& dir,
                        const nlohmann::json& zones, const nlohmann::json& heap);

}  // namespace polydem::test
