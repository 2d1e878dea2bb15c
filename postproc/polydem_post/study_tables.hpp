// Tables 4, 5 and 6 of Hoehner et al. (2012) from a study results tree (study_results.hpp).
//
// Table 4: the residual mass in the flat-bottom hoppers (designs 1 and 2) as a percentage of the initial
// fill at t = 20 s (paper 5.2), or at the run's flow stop or empty hopper before that (run.hpp: the run
// driver ends a run whose flow has stopped, and records the evidence).
// Tables 5 and 6: the deviation of each shape's mass-flow rate from that of the sphere run of the same
// design, in percent, for the 30 degree (designs 3, 4) and 60 degree (5, 6) hoppers. A rate is minus
// the least-squares slope of the mass in the hopper over a window that starts when the orifice is fully
// open (plus an offset); the paper averages over 1 s for spheres and clusters in design 5 and over 2 s
// for every other shape there (5.4), and over "the first few seconds" in designs 3 and 4 (5.3), for
// which we take 2 s as well. Each rate comes with the fit's r^2 beside it.
//
// Every number comes from the frames; each run's frames are checked against its mass.csv. An archived run
// (archived_run.hpp) gives the frames' series from its hopper_mass.csv and the check made when it was
// archived. What cannot be
// answered is collected, per run, rather than stopping at the first: a run still running, failed or
// stopped before the Table 4 time, a window past the end of a run's frames, a design without its sphere
// run, runs made by different binaries (input problems), and frames that disagree with mass.csv.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "polydem_post/discharge.hpp"
#include "polydem_post/discharge_steadiness.hpp"
#include "polydem_post/study_results.hpp"
#include "polydem_post/time_window.hpp"

namespace polydem {

struct TableOptions {
  double horizon = 20.0;             // s: the time of Table 4's residual (paper 5.2)
  double window_offset = 0.0;        // s after the orifice is fully open, where every rate window starts
  double window_length = 2.0;        // s: designs 3, 4 and 6, and polyhedra in design 5
  double short_window_length = 1.0;  // s: spheres and clusters in design 5 (paper 5.4)
  double tolerance = 1e-9;           // kg: largest accepted |frame mass - mass.csv mass|
  bool allow_mixed_binaries = false;
  SteadinessOptions steadiness;  // over each run's rate window (discharge_steadiness.hpp)
};

// The rate window of a run of `design` with this shape (paper 5.3-5.4).
double window_length_for(const StudyRun& run, const TableOptions& options);

struct RunResult {
  const StudyRun* run = nullptr;
  std::size_t frames = 0;
  double initial_mass = 0.0;         // kg
  double residual_time = 0.0;        // s: the horizon, or the last frame of a run that stopped before it
  double residual_mass = 0.0;        // kg
  std::optional<TimeWindow> window;  // the rate window, when the frames cover it
  std::optional<LineFit> fit;        // of the frame mass over the window
  MassCsvCheck check;                // made now, or (archived) when the run was archived
  bool archived = false;             // read from an archive (archived_run.hpp), not from frames and mass.csv
  std::optional<Steadiness> steadiness;  // from mass.csv (archived: the frame series) over the rate window
  std::string steadiness_problem;        // why not, when there is a rate window but no steadiness

  double residual_percent() const { return 100.0 * residual_mass / initial_mass; }
  double rate() const { return fit ? -fit->slope : 0.0; }  // kg/s
};

struct StudyTables {
  std::vector<RunResult> runs;              // in the order of StudyResults::runs
  std::vector<std::string> input_problems;  // exit 2: what is missing, each naming the run
  std::vector<std::string> disagreements;   // exit 3: frames vs mass.csv, each naming the run
  bool ok() const { return input_problems.empty() && disagreements.empty(); }
};

StudyTables analyse_study(const StudyResults& results, const TableOptions& options);

// Tables 4-6 and the steadiness table as Markdown (shapes as rows, designs as columns), with how each
// number was taken.
std::string tables_markdown(const StudyTables& tables, const TableOptions& options);

struct TextFile {
  std::string name;  // file name, e.g. "table4.csv"
  std::string text;
};
// table4.csv, table5.csv, table6.csv, steadiness.csv (one row per shape, columns per design) and runs.csv
// (one row per run: status, stop, residual, rate and fit, frames check, wall time, binary), numbers that read
// back exactly, empty cells where a shape was not run.
std::vector<TextFile> tables_csv(const StudyTables& tables);

}  // namespace polydem
