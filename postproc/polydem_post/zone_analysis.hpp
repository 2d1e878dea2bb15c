// Flow zones of a hopper run: mass flow or core (funnel) flow, measured from the frames.
//
// Jenike's definitions (postproc/DESIGN.md, Zones): in mass flow all the material in the hopper moves
// whenever any is withdrawn, so the material next to the walls moves too; in funnel (core) flow the material
// flows in a channel above the orifice and the material beside the walls stays where it is. The measurement
// follows that wording with a mass-flow index taken from the DEM hopper literature: per horizontal band, the
// mean downward velocity of the bodies next to the side walls over that of the bodies on the centre line
// (Ketterhagen et al., Powder Technol. 195 (2009) 1-10, after Johanson; mass flow when the index is at
// least 0.3). Beside it: the fraction of the bed that is stagnant (mean speed below a stated fraction of
// the orifice velocity) and the height up to which the flow is confined to a core.
//
// The velocity field is coarse-grained over a time window (default: from the orifice fully open + 0.5 s,
// the time of the paper's Figs. 11, 13, 15, over 1 s) on a grid of square cells in x-z, each cell averaged
// over the whole depth y (optionally also a 3-D grid). A cell's velocity is the mass-weighted mean of the
// velocities of the body centres that fall in it, over every frame of the window; its occupancy is the
// mean number of bodies in it per frame. Grid, thresholds and the decision are described in
// postproc/DESIGN.md, section Zones.
#pragma once

#include <array>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "polydem_post/run_collection.hpp"
#include "polydem_post/time_window.hpp"
#include "polydem_post/zone_frame.hpp"
#include "polydem_post/zone_run_info.hpp"

namespace polydem {

enum class FlowVerdict {
  kMassFlow,         // index >= threshold: the material next to the walls moves with the core
  kCoreFlow,         // index < threshold: the flow is a channel between slower or stagnant walls
  kNoFlow,           // bodies in the hopper, but nothing moves through the orifice (a stopped or arched bed)
  kNotEnoughBodies,  // too few bodies to measure: not a verdict
};
std::string_view verdict_name(FlowVerdict verdict);

enum class CellZone : int {
  kOutside = -1,  // outside the hopper (below a sloped wall) or, for a body, outside the grid
  kEmpty = 0,     // occupancy below the minimum: not part of the bed
  kStagnant = 1,  // mean speed below the stagnant speed
  kFlowing = 2,
};

struct ZoneOptions {
  std::optional<double> window_start;  // s; default: gate_open_end_time + 0.5
  double window_length = 1.0;          // s, >= 0
  std::optional<double> cell_size;     // m; default: the median bounding diameter in the run's first frame
  std::optional<double> wall_band;     // m: width of the wall and centre-line bands; default: the cell size
  double min_occupancy = 1.0;          // bodies per frame a cell or band needs to count
  double mass_flow_threshold = 0.3;    // index at or above which the verdict is mass flow
  double stagnant_fraction = 0.01;     // stagnant: mean speed below this fraction of the orifice velocity
  double no_flow_speed = 0.01;         // m/s: an orifice velocity below this is no flow
  double min_bodies = 100.0;           // mean bodies in the hopper per frame needed for any verdict
  bool grid_3d = false;                // also coarse-grain on cubic cells in x, y, z
  UnfinishedRun unfinished = UnfinishedRun::kRefuse;  // kAllow: read the frames a stopped run wrote
};

// Cells of size cell_size from origin (the box's -x, -y corner in the orifice plane), nx * ny * nz of
// them; ny = 1 for the depth-averaged grid. Cell (i, j, k) is entry i + nx (j + ny k).
struct ZoneGrid {
  double cell_size = 0.0;  // m
  std::array<double, 3> origin{};
  int nx = 0, ny = 0, nz = 0;
  std::array<double, 3> spacing() const;  // m; the depth-averaged grid is one cell of the full depth in y
  double depth = 0.0;                     // m, the y extent of the depth-averaged grid's one cell

  std::vector<double> occupancy;                // bodies per frame
  std::vector<double> mass;                     // kg, time-mean mass of the bodies in the cell
  std::vector<std::array<double, 3>> velocity;  // m/s, mass-weighted mean; NaN when no body fell in it
  std::vector<CellZone> zone;

  std::size_t size() const { return static_cast<std::size_t>(nx) * ny * nz; }
  std::size_t index(int i, int j, int k) const {
    return static_cast<std::size_t>(i) +
           static_cast<std::size_t>(nx) * (j + static_cast<std::size_t>(ny) * k);
  }
};

// One horizontal band (one grid row) of the mass-flow index.
struct ZoneBand {
  double z_low = 0.0, z_high = 0.0;       // m above the orifice plane
  double wall_occupancy = 0.0;            // bodies per frame within wall_band of either side wall
  double centre_occupancy = 0.0;          // bodies per frame within wall_band / 2 of the centre line x = 0
  double wall_downward_velocity = 0.0;    // m/s, mass-weighted mean of -v_z; NaN when no body
  double centre_downward_velocity = 0.0;  // m/s
  bool evaluated = false;                 // both bands occupied, apart, and the centre flowing
  double index = 0.0;                     // wall / centre downward velocity; NaN unless evaluated
};

struct ZoneReport {
  std::filesystem::path run_dir;
  TimeWindow window;
  std::vector<std::filesystem::path> frame_files;  // the window's particle frames, ascending in time
  std::vector<double> frame_times;                 // s
  ZoneOptions options;                             // as given
  double cell_size = 0.0;                          // m, as used
  double wall_band = 0.0;                          // m, as used
  double probe_floor_z = 0.0;                      // m
  ZoneHopper hopper;

  double mean_bodies_in_hopper = 0.0;  // per frame, by the probe rule of output_contract.hpp
  double orifice_occupancy = 0.0;      // bodies per frame within one cell above the orifice opening
  double orifice_velocity = 0.0;       // m/s, their mass-weighted mean downward velocity
  double stagnant_speed = 0.0;         // m/s: stagnant_fraction * max(orifice_velocity, no_flow_speed)

  std::vector<ZoneBand> bands;  // one per grid row, bottom first
  FlowVerdict verdict = FlowVerdict::kNotEnoughBodies;
  std::string reason;              // why the verdict (for not enough bodies: which count fell short)
  double index = 0.0;              // pooled over the evaluated bands; NaN unless mass or core flow
  double stagnant_fraction = 0.0;  // of the bed's mass (occupied cells); NaN when no cell is occupied
  double bed_height = 0.0;         // m: top of the highest grid row holding an occupied cell
  double core_height = 0.0;        // m: top of the highest evaluated band whose index is below threshold

  ZoneGrid grid;                    // x-z, depth averaged
  std::optional<ZoneGrid> grid_3d;  // with options.grid_3d

  // The zone of the depth-averaged cell holding a body centre; kOutside outside the grid.
  CellZone zone_at(const std::array<double, 3>& center) const;
};

// Reads the window's particle frames of run_dir one at a time and classifies the flow. Throws
// InputError for a missing or corrupt frame, frames whose run constants differ, or a run.json whose
// gate_open_end disagrees with the frames; RequestError for options out of range or a window the
// frames do not cover (it names the frame time range).
ZoneReport analyse_zones(const std::filesystem::path& run_dir, const ZoneRunInfo& info,
                         const ZoneOptions& options);

// The same on frames already in memory, for callers that make their own (tests). The frames must share
// probe_floor_z; `window` only labels the report.
ZoneReport analyse_zone_frames(const std::vector<ZoneFrame>& frames, const ZoneHopper& hopper,
                               const TimeWindow& window, const ZoneOptions& options);

// One line starting "zones result: ", for a person or a script.
std::string zones_result_line(const ZoneReport& report);

}  // namespace polydem
