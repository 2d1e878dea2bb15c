// Synthetic study runs for the tests of the tables, the archive and the study commands: a run directory
// of a LinearDischarge (synthetic_run.hpp) plus the run.json of its design and shape, and the table
// options that fit the synthetic runs' 2 s.
#pragma once

#include <filesystem>
#include <string>

#include "polydem_post/study_tables.hpp"

namespace polydem {

struct TreeRun {
  std::string name;
  int design = 1;
  std::string shape = "sphere";
  std::string contact_points = "2";
  int bodies = 40;          // with 0.25 kg bodies: 10 kg, 1 kg left at t = 2 s (10 %)
  double body_mass = 0.25;  // kg: the rate is body_mass / 0.05 s
  int frame_count = 41;     // t = 0 .. 2 s
  std::string status = "finished";
  std::string stop_reason = "end_time";
  std::string binary_hash = "00000000000000aa";
};

// root/NAME: the frames, mass.csv and run.json of `run`.
void write_tree_run(const std::filesystem::path& root, const TreeRun& run);

// The synthetic runs end at t = 2 s and open at 0.2 s: the Table 4 time and the windows fit inside.
TableOptions synthetic_table_options();

}  // namespace polydem
