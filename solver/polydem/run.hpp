// The run driver: steps a Solver to the end time and is the observer of the run: frames at the frame
// interval, the mass record at the mass interval, run.json, and a progress line on a terminal.
#pragma once

#include <cstdint>
#include <filesystem>
#include <ostream>
#include <string>

#include "polydem/solver.hpp"

namespace polydem {

struct RunOptions {
  std::filesystem::path output_directory;
  bool overwrite = false;    // replace an earlier run's files in output_directory
  bool progress = false;     // print a progress line (to the log stream, with carriage returns)
  std::string command_line;  // echoed in run.json
};

struct RunSummary {
  std::int64_t steps = 0;
  double wall_seconds = 0.0;
  double body_steps = 0.0;  // sum over steps of the live body count
  std::uint64_t state_hash = 0;
  int frames = 0;
  HopperMass final_mass;
};

// Refuses (InputError) a directory that holds an earlier run unless overwrite is set, in which case the
// earlier run's files (and only those) are removed. Creates the directory. Call before anything else is
// written.
void prepare_output_directory(const std::filesystem::path& directory, bool overwrite);

// Runs to the scene's end time. On SimulationError the frames written so far stay, run.json records the
// failure and mass.csv the record up to it, and the error is rethrown.
RunSummary run(Solver& solver, const RunOptions& options, std::ostream& log);

std::string hash_hex(std::uint64_t hash);

}  // namespace polydem
