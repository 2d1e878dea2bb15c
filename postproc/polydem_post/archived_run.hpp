// An archived run: a finished run kept without its frames and mass.csv (5-2000 MB a run), so that a
// results tree can be committed and its tables and curves made again from what it keeps.
//
// Rationale
// ---------
// The study's tables and plots come from the frames, checked against mass.csv. Those are too large to
// keep, and a machine that is replaced takes them with it: then a committed results tree could no longer
// be re-tabulated, and adding one run meant editing tables by hand. An archive keeps, per run,
//   run.json         the run's own record (scene, provenance, stop and its evidence),
//   hopper_mass.csv  the mass and body count in the hopper at every frame, from the frames (the series
//                    the tables fit; written exactly, so it reads back to the same doubles),
//   archive.json     what was measured from the frames and mass.csv when the run was archived and cannot
//                    be measured again: the frames-vs-mass.csv check, and (optional) the run's zones and
//                    heap results as the table commands computed them.
// `polydem-post tables` and `plot` read an archived run as they read a live one, from hopper_mass.csv:
// every rate, residual and curve is the same number. The steadiness is binned from the same series; its
// bin edges (0.1 s) fall on frame times (0.05 s), where frames and mass.csv agree to the check's
// tolerance. `zones --table` and `heap --table` take an archived run's row from archive.json.
// A directory is an archived run when it holds archive.json and no run.pvd: a live run is always read
// from its frames, never from a summary beside them.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "polydem_post/discharge.hpp"
#include "polydem_post/hopper_mass.hpp"
#include "polydem_post/mass_csv.hpp"
#include "polydem_post/run_info.hpp"

namespace polydem {

inline constexpr const char* kArchiveJsonName = "archive.json";
inline constexpr const char* kHopperMassCsvName = "hopper_mass.csv";
inline constexpr int kArchiveVersion = 1;

// archive.json holds, and no run.pvd is beside it.
bool is_archived_run(const std::filesystem::path& run_dir);

// A value of an archived table row (archive.json's "zones" or "heap", named `section`): a number, NaN
// where the row holds null (an empty cell), or a count (a whole number, 0 to `largest`). Throws
// InputError naming the file and section.key when the key is missing or holds something else.
double archived_row_number(const nlohmann::json& row, const char* section, const char* key,
                           const std::filesystem::path& file);
std::size_t archived_row_count(const nlohmann::json& row, const char* section, const char* key,
                               const std::filesystem::path& file, double largest);

struct ArchivedRun {
  HopperSeries series;   // from hopper_mass.csv; initial mass and gate time from run.json
  MassCsvCheck check;    // as recorded (row_of_frame empty)
  nlohmann::json zones;  // the zones table's row when archived, or null
  nlohmann::json heap;   // the heap table's row when archived, or null
};

// Reads RUN_DIR/hopper_mass.csv and RUN_DIR/archive.json for the run whose run.json is `info`. Throws
// InputError naming the file and line for a missing file, a header other than
// "time_s,mass_in_hopper_kg,bodies_in_hopper", a field that is not a finite non-negative number (a count:
// an integer), times that do not rise, no rows, an archive.json that is not JSON, of another
// archive_version, or without its check fields, or a frame count that is not the file's row count.
ArchivedRun read_archived_run(const RunInfo& info);

// The series as a record at the frame times, for the steadiness, which reads the mass and body count in
// the hopper at its bin edges: time, mass_in_hopper and bodies_in_hopper are filled, the discharged
// columns are left empty.
MassCsv series_as_mass_record(const HopperSeries& series);

// The series of a run as the tables and plots use it: from the frames of a live run, from
// hopper_mass.csv of an archived one.
HopperSeries read_run_series(const std::filesystem::path& run_dir, const RunInfo& info);

// Archives the finished run in run_dir into out_dir (created; must not hold a run yet): reads its frames
// and mass.csv, checks them against each other with `tolerance` (kg), and writes run.json (a copy),
// hopper_mass.csv and archive.json with the check and, when given, the zones and heap rows. Refuses
// (InputError) an unfinished run, and (RequestError) a check that fails or an out_dir that already holds
// a run.json. Returns the check.
MassCsvCheck archive_run(const std::filesystem::path& run_dir, const std::filesystem::path& out_dir,
                         double tolerance, const nlohmann::json& zones = nullptr,
                         const nlohmann::json& heap = nullptr);

}  // namespace polydem
