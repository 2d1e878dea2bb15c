// `polydem-post zones --table RESULTS_DIR`: the zones verdict of every run of a study results tree, shape
// by design, beside the study's Tables 4-6. Each subdirectory of RESULTS_DIR holding a run.json is one
// run; it is placed by its run.json (hopper.design, particles.shape, polyhedra.contact_points), never by
// its directory name. Polyhedra run with the paper's approach #1 get their own row ("ps3 #1").
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "polydem_post/zone_analysis.hpp"

namespace polydem {

struct ZoneTableEntry {
  std::filesystem::path run_dir;
  int design = 0;
  std::string row;  // shape, with " #1" for approach #1
  // Empty when the run cannot answer the request. For an archived run (archived_run.hpp) only what the
  // table shows: verdict, reason, index, stagnant fraction, core and bed height, orifice velocity,
  // bodies in the hopper, window and cell size.
  std::optional<ZoneReport> report;
  std::size_t frames = 0;  // in the window
  std::string unanswered;  // why not (for example a window past the run's last frame)
  bool archived = false;   // taken from archive.json, measured when the run was archived
};

struct ZoneTable {
  std::filesystem::path results_dir;
  ZoneOptions options;
  std::vector<ZoneTableEntry> entries;  // in row order, then design
  std::vector<std::string> rows;        // sphere, cls1-3, ps1-3, then approach #1, then any other shape
  std::vector<int> designs;             // ascending
};

// Throws InputError when RESULTS_DIR is not a directory or holds no run, when a run is not finished or
// is corrupt, or when two runs claim the same design and row (both are named). A run whose frames cannot
// answer the options (RequestError) stays in the table as unanswered, and so does an archived run whose
// archive holds no zones row or one measured with other options (its frames are gone).
ZoneTable build_zone_table(const std::filesystem::path& results_dir, const ZoneOptions& options);

std::string zone_table_markdown(const ZoneTable& table);

// Where a row (a shape, "ps3 #1" for approach #1) goes in a table: sphere, cls1-3, ps1-3, then approach #1
// rows, then any other shape (all at one rank; order those by name).
std::size_t zone_row_rank(const std::string& row);
// One line per run: run,design,shape,verdict,index,stagnant_fraction,core_height_m,bed_height_m,
// orifice_velocity_m_s,bodies_in_hopper,window_start_s,window_end_s,frames,cell_size_m,reason.
std::string zone_table_csv(const ZoneTable& table);

// A run's zones row for its archive.json (archived_run.hpp): the CSV's columns and the options they were
// measured with; a run that could not answer keeps its reason as "unanswered".
nlohmann::json zone_archive_row(const std::optional<ZoneReport>& report, const std::string& unanswered,
                                const ZoneOptions& options);

}  // namespace polydem
