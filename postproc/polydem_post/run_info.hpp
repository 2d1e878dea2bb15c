// RUN_DIR/run.json, the solver's record of a run: what it was (the resolved scene), whether and how it
// ended, and where it came from. The study's tables and flow zones identify a run by these fields, never
// by its directory name. The file is JSON written by polydem-solve with nlohmann::json: numbers are
// numbers, NaN is null; files from before that (run_json_version absent, every scene value a string) are
// read too, with the scene values parsed from their text.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace polydem {

struct RunInfo {
  std::filesystem::path file;  // RUN_DIR/run.json
  int version = 1;             // run_json_version; 1 for the hand-written files before it existed

  std::string status;           // "running" (or killed), "finished", "failed"
  std::string stop_reason;      // "end_time", "flow_stopped", "hopper_empty"; empty unless finished (v2)
  double simulated_time = 0.0;  // s, where the run is or ended
  double end_time = 0.0;        // s, time.end_time

  // The scene keys a study needs to place the run.
  int design = 0;                // hopper.design
  std::string shape;             // particles.shape
  std::string contact_points;    // polyhedra.contact_points: "1" or "2"
  double gate_open_start = 0.0;  // s
  double gate_open_end = 0.0;    // s
  double initial_mass = 0.0;     // kg

  // Provenance (empty when the file does not have it).
  std::string input_hash;
  std::string binary_hash;
  std::string polydem_version;
  double wall_seconds = 0.0;
  int threads = 0;

  nlohmann::json json;  // the whole file, for anything else

  bool finished() const { return status == "finished"; }
  // A scene value as a number or as text. Throws InputError naming run.json and the key when it is
  // missing or of the wrong kind.
  double scene_number(const std::string& key) const;
  std::string scene_text(const std::string& key) const;
};

// Throws InputError naming RUN_DIR/run.json when it is missing, not JSON, or lacks a field above (or has
// it with the wrong type).
RunInfo read_run_info(const std::filesystem::path& run_dir);

}  // namespace polydem
