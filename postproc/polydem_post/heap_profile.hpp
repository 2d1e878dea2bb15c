// The heap left in a flat-bottom hopper after discharge, and the angle of its surface: the drained
// angle of repose, measured from one particle frame.
//
// Why: the paper's Fig. 10 shows cubes piled up in the corners of the flat bin at the end of design 1
// (its finding 3), and the mass left behind (Table 4) is set by how steep the bed beside the orifice can
// stand. How steep that is, per shape, is a number one can check against the literature, where a picture
// is not.
//
// The measure. Bodies still in the hopper (the probe rule of output_contract.hpp) are sorted into
// vertical columns of a square grid laid from the box's side and front walls inwards; a column's
// surface is the highest top (centre z + bounding radius) of a body whose centre lies in it, measured
// from the orifice plane, and 0 for a column with no body. The front and back walls hold a heap up (a
// narrow box supports its bed on them), so only the columns at least `wall_clearance` from them form
// the profile: per row of columns at one x, the median of their surfaces. Each side of the orifice
// (-x and +x) has the rows between the orifice edge and its side wall; the row against the side wall is
// reported but left out of the fit (bodies stacked against a flat wall are not the free slope), and so
// are rows with no body (the bare floor at the heap's toe). The angle is atan of the least-squares
// slope of height against distance from the centre line, over the rows that remain, from the horizontal;
// it needs at least three of them. See postproc/DESIGN.md, "Heap".
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "polydem_post/run_collection.hpp"
#include "polydem_post/zone_frame.hpp"
#include "polydem_post/zone_run_info.hpp"

namespace polydem {

struct HeapOptions {
  std::optional<double> time;            // s, a frame time; default: the run's last frame
  std::optional<double> column_width;    // m; default: the median bounding diameter in the hopper
  std::optional<double> wall_clearance;  // m from the front and back walls; default: one column width
  UnfinishedRun unfinished = UnfinishedRun::kRefuse;
};

// One side of the orifice: the rows of columns from the orifice edge out to the side wall.
struct HeapSide {
  int sign = 1;                  // -1: the -x side, +1: the +x side
  std::vector<double> distance;  // m, |x| of the row's centre from the centre line, ascending
  std::vector<double> height;    // m above the orifice plane, the median surface of the row
  std::vector<bool> fitted;      // the rows the angle is fitted over
  bool measured = false;         // at least three rows fitted
  std::string reason;            // why not measured
  double angle_deg = 0.0;        // atan(slope), from the horizontal; NaN unless measured
  double r2 = 0.0;               // of the fit; NaN unless measured
  double wall_height = 0.0;      // m, the row against the side wall
};

struct HeapReport {
  std::filesystem::path run_dir;
  std::filesystem::path frame_file;
  double time = 0.0;  // s
  ZoneHopper hopper;
  std::size_t bodies_in_hopper = 0;
  double column_width = 0.0;    // m, as used
  double wall_clearance = 0.0;  // m, as used
  int profile_columns = 0;      // columns per row inside the clearance (the median's sample)
  HeapSide minus_x, plus_x;
  double mean_angle_deg = 0.0;  // of the measured sides; NaN when neither is
};

// The heap of one frame already in memory (tests, callers with their own frames). Throws RequestError
// for a sloped hopper (the drained angle of a flat bottom is the question; a sloped wall is a floor at
// another angle), options out of range, or a clearance that leaves no column between the front and back
// walls. A frame with no body in the hopper is a report whose sides say so, not an error.
HeapReport analyse_heap_frame(const ZoneFrame& frame, const ZoneHopper& hopper, const HeapOptions& options);

// Reads the run's frame at options.time (the last frame by default; another time must be a frame time,
// and the message names the nearest ones) and measures its heap. Throws InputError for a missing or
// corrupt run or frame, or an unfinished run unless options allow it; RequestError as above.
HeapReport analyse_heap(const std::filesystem::path& run_dir, const ZoneRunInfo& info,
                        const HeapOptions& options);

// The heap at every frame from `from` (s) on, in time order: to see when a heap has stopped changing, or
// slides again. Options as for analyse_heap, but options.time is not used. Throws as analyse_heap, and
// RequestError when no frame is at or after `from`.
std::vector<HeapReport> analyse_heap_series(const std::filesystem::path& run_dir, const ZoneRunInfo& info,
                                            const HeapOptions& options, double from);

// time_s,bodies_in_hopper,minus_x_deg,plus_x_deg,drained_angle_deg,minus_x_wall_height_m,
// plus_x_wall_height_m, one line per report; an unmeasured angle is empty.
std::string heap_series_csv(const std::vector<HeapReport>& series);

// One line starting "heap result: ", for a person or a script.
std::string heap_result_line(const HeapReport& report);

// The rows of both sides: side,distance_m,height_m,fitted.
std::string heap_profile_csv(const HeapReport& report);

// `polydem-post heap --table RESULTS_DIR`: the heap of every flat-bottom run of a study results tree at
// its last frame. Runs are placed by their run.json (design, shape, approach), as in zone_table.hpp.
struct HeapTableEntry {
  std::filesystem::path run_dir;
  int design = 0;
  std::string row;  // shape, with " #1" for approach #1
  // For an archived run (archived_run.hpp) only what the table shows: time, bodies in the hopper,
  // column width, and per side whether it was measured, its angle and its wall height.
  HeapReport report;
  bool archived = false;
};

// Throws InputError when RESULTS_DIR is not a directory or holds no flat-bottom run, when a run is not
// finished or is corrupt, when two runs claim the same design and row, or when an archived run has no
// heap row; RequestError when options other than the defaults meet an archived run (its frames are
// gone). Runs of sloped designs are left out (named in `skipped`).
std::vector<HeapTableEntry> build_heap_table(const std::filesystem::path& results_dir,
                                             const HeapOptions& options,
                                             std::vector<std::filesystem::path>& skipped);
std::string heap_table_markdown(const std::vector<HeapTableEntry>& entries);
// run,design,shape,time_s,bodies_in_hopper,column_width_m,minus_x_deg,plus_x_deg,drained_angle_deg,
// minus_x_wall_height_m,plus_x_wall_height_m; an unmeasured angle is empty.
std::string heap_table_csv(const std::vector<HeapTableEntry>& entries);

// A run's heap row for its archive.json: the CSV's columns, measured with the default options.
nlohmann::json heap_archive_row(const HeapReport& report);

}  // namespace polydem
