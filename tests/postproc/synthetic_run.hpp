// Writes run directories the way the solver's frame writer is specified to (output_contract.hpp), with
// VTK's XML writer in appended mode, so tests know the exact answer for every frame.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace polydem {

struct SyntheticBody {
  std::int64_t id = 0;
  double mass = 1.0;              // kg
  double center_z = 1.0;          // m
  double bounding_radius = 0.01;  // m
  int points = 1;                 // sub-spheres; body-level values repeated on each
};

struct SyntheticFrame {
  double time = 0.0;  // s
  std::vector<SyntheticBody> bodies;
};

struct SyntheticRunSettings {
  double probe_floor_z = 0.0;       // m
  double initial_mass = 10.0;       // kg
  double gate_open_end_time = 0.2;  // s
  int format_version = 1;           // version 1 (no polyhedra): readers must still accept it
  bool format_version_as_int32 = false;
  std::set<std::string> omitted_point_arrays;  // contract arrays not written
  std::set<std::string> omitted_field_arrays;
};

// A temporary directory, removed with its contents when the object dies.
class ScratchDir {
 public:
  ScratchDir();
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

void write_particle_frame(const std::filesystem::path& file, const SyntheticFrame& frame,
                          const SyntheticRunSettings& settings);

// particles_NNNNNN.vtu and walls_NNNNNN.vtu per frame, and run.pvd listing both parts.
void write_frames(const std::filesystem::path& run_dir, const std::vector<SyntheticFrame>& frames,
                  const SyntheticRunSettings& settings);

struct MassCsvRow {
  double time = 0.0;
  double mass_in_hopper = 0.0;
  double discharged_mass = 0.0;
  std::int64_t bodies_in_hopper = 0;
  std::int64_t bodies_discharged = 0;
};

// mass.csv with the contract header, numbers with 17 significant digits.
void write_mass_csv(const std::filesystem::path& run_dir, const std::vector<MassCsvRow>& rows);

// The test's own statement of the probe rule, independent of the library's.
MassCsvRow expected_row(const SyntheticFrame& frame, const SyntheticRunSettings& settings);

// The run used by most tests: `bodies` bodies of `body_mass` kg, at rest until the gate is fully open,
// then one body per frame interval moved below the floor; bodies discharged three frames ago leave
// through the sink. The mass in the hopper is constant, then falls at exactly body_mass / frame_dt.
struct LinearDischarge {
  int bodies = 40;
  double body_mass = 0.25;  // kg
  double frame_dt = 0.05;   // s
  int frame_count = 41;     // t = 0 .. 2 s
  int points_per_body = 1;
  SyntheticRunSettings settings;

  double rate() const { return body_mass / frame_dt; }  // kg/s
  std::vector<SyntheticFrame> frames() const;
};

// Frames, walls, run.pvd and a mass.csv with a row at every frame time and one halfway between frames.
void write_linear_discharge_run(const std::filesystem::path& run_dir, const LinearDischarge& run);

// RUN_DIR/run.json as polydem-solve writes it (run_json_version 2), with the fields postproc reads.
struct SyntheticRunJson {
  std::string status = "finished";
  std::string stop_reason = "end_time";
  double simulated_time = 2.0;  // s
  double end_time = 2.0;        // s
  int design = 1;
  std::string shape = "sphere";
  std::string contact_points = "2";
  double gate_open_start = 0.1;  // s
  double gate_open_end = 0.2;    // s
  double initial_mass = 10.0;    // kg
  std::string binary_hash = "00000000000000aa";
  double wall_seconds = 12.5;
};
void write_run_json(const std::filesystem::path& run_dir, const SyntheticRunJson& run);

std::string read_text(const std::filesystem::path& file);
void write_text(const std::filesystem::path& file, const std::string& text);

}  // namespace polydem
