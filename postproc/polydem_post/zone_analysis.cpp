#include "polydem_post/zone_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "polydem_post/errors.hpp"
#include "polydem_post/hopper_mass.hpp"
#include "polydem_post/number_text.hpp"
#include "polydem_post/run_collection.hpp"

namespace polydem {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// run.json holds the gate time as the text the user wrote; the frames hold the double the solver used.
constexpr double kGateTimeTolerance = 1e-6;  // s

// Sums over every body sample of the window that fell in one cell or band.
struct Sums {
  double samples = 0.0;
  double mass = 0.0;                 // kg
  std::array<double, 3> momentum{};  // kg m/s
  double downward_momentum = 0.0;    // kg m/s, of -v_z

  void add(double m, const std::array<double, 3>& v) {
    samples += 1.0;
    mass += m;
    for (int c = 0; c < 3; ++c) momentum[c] += m * v[c];
    downward_momentum -= m * v[2];
  }
  double downward_velocity() const { return mass > 0.0 ? downward_momentum / mass : kNaN; }
};

int cell_of(double offset, double cell, int count) {
  return std::clamp(static_cast<int>(std::floor(offset / cell)), 0, count - 1);
}

ZoneGrid empty_grid(const ZoneHopper& hopper, double cell, bool three_d) {
  ZoneGrid grid;
  grid.cell_size = cell;
  grid.origin = {-hopper.width / 2.0, -hopper.depth / 2.0, 0.0};
  // A cell straddling the box wall is kept: it holds the bodies against that wall.
  const auto cells = [cell](double extent) {
    return std::max(1, static_cast<int>(std::ceil(extent / cell - 1e-9)));
  };
  grid.nx = cells(hopper.width);
  grid.ny = three_d ? cells(hopper.depth) : 1;
  grid.nz = cells(hopper.top());
  grid.depth = hopper.depth;
  grid.occupancy.assign(grid.size(), 0.0);
  grid.mass.assign(grid.size(), 0.0);
  grid.velocity.assign(grid.size(), {kNaN, kNaN, kNaN});
  grid.zone.assign(grid.size(), CellZone::kEmpty);
  return grid;
}

class ZoneAccumulator {
 public:
  ZoneAccumulator(const ZoneHopper& hopper, double floor_z, double cell, double wall_band, bool three_d)
      : hopper_(hopper),
        floor_z_(floor_z),
        cell_(cell),
        wall_band_(wall_band),
        grid_(empty_grid(hopper, cell, false)),
        cells_(grid_.size()),
        wall_(static_cast<std::size_t>(grid_.nz)),
        centre_(static_cast<std::size_t>(grid_.nz)) {
    if (three_d) {
      grid_3d_ = empty_grid(hopper, cell, true);
      cells_3d_.resize(grid_3d_->size());
    }
  }

  void add(const ZoneFrame& frame) {
    ++frames_;
    for (std::size_t body = 0; body < frame.id.size(); ++body) {
      const auto& p = frame.center[body];
      const auto& v = frame.velocity[body];
      const double m = frame.mass[body];
      if (!is_discharged(p[2], frame.bounding_radius[body], floor_z_)) bodies_in_hopper_ += 1.0;
      const double z = p[2] - floor_z_;
      if (z < 0.0 || z >= grid_.nz * cell_) continue;
      const int i = cell_of(p[0] - grid_.origin[0], cell_, grid_.nx);
      const int k = cell_of(z, cell_, grid_.nz);
      cells_[grid_.index(i, 0, k)].add(m, v);
      if (grid_3d_) {
        const int j = cell_of(p[1] - grid_3d_->origin[1], cell_, grid_3d_->ny);
        cells_3d_[grid_3d_->index(i, j, k)].add(m, v);
      }
      // Distance to the side wall at the body's own height, so a sloped wall is followed exactly.
      const double from_wall = hopper_.half_width_at(z) - std::abs(p[0]);
      if (from_wall <= wall_band_) wall_[static_cast<std::size_t>(k)].add(m, v);
      if (std::abs(p[0]) <= wall_band_ / 2.0) centre_[static_cast<std::size_t>(k)].add(m, v);
      if (z < cell_ && std::abs(p[0]) <= hopper_.orifice_width / 2.0 &&
          std::abs(p[1]) <= hopper_.orifice_depth / 2.0) {
        orifice_.add(m, v);
      }
    }
  }

  ZoneReport finish(const ZoneOptions& options) const {
    ZoneReport report;
    report.options = options;
    report.cell_size = cell_;
    report.wall_band = wall_band_;
    report.probe_floor_z = floor_z_;
    report.hopper = hopper_;
    const double frames = static_cast<double>(frames_);
    report.mean_bodies_in_hopper = frames > 0 ? bodies_in_hopper_ / frames : 0.0;
    report.orifice_occupancy = frames > 0 ? orifice_.samples / frames : 0.0;
    report.orifice_velocity = orifice_.downward_velocity();
    const double reference_speed = std::isfinite(report.orifice_velocity)
                                       ? std::max(report.orifice_velocity, options.no_flow_speed)
                                       : options.no_flow_speed;
    report.stagnant_speed = options.stagnant_fraction * reference_speed;

    report.grid = classified(grid_, cells_, options.min_occupancy, report.stagnant_speed);
    if (grid_3d_) {
      // The same occupancy per unit volume as a depth-averaged cell.
      report.grid_3d = classified(*grid_3d_, cells_3d_, options.min_occupancy * cell_ / hopper_.depth,
                                  report.stagnant_speed);
    }
    measure_bed(report);
    measure_bands(report, options);
    decide(report, options);
    return report;
  }

 private:
  ZoneGrid classified(const ZoneGrid& shape, const std::vector<Sums>& sums, double min_occupancy,
                      double stagnant_speed) const {
    ZoneGrid grid = shape;
    const double frames = static_cast<double>(frames_);
    for (int k = 0; k < grid.nz; ++k) {
      for (int j = 0; j < grid.ny; ++j) {
        for (int i = 0; i < grid.nx; ++i) {
          const std::size_t c = grid.index(i, j, k);
          const Sums& s = sums[c];
          grid.occupancy[c] = frames > 0 ? s.samples / frames : 0.0;
          grid.mass[c] = frames > 0 ? s.mass / frames : 0.0;
          if (s.mass > 0.0) {
            for (int d = 0; d < 3; ++d) grid.velocity[c][d] = s.momentum[d] / s.mass;
          }
          const double x = grid.origin[0] + (i + 0.5) * cell_;
          const double z = (k + 0.5) * cell_;
          const bool outside_y =
              grid.ny > 1 && std::abs(grid.origin[1] + (j + 0.5) * cell_) > hopper_.half_depth_at(z);
          if (std::abs(x) > hopper_.half_width_at(z) || outside_y) {
            grid.zone[c] = CellZone::kOutside;
          } else if (grid.occupancy[c] < min_occupancy || s.mass <= 0.0) {
            grid.zone[c] = CellZone::kEmpty;
          } else {
            const auto& u = grid.velocity[c];
            const double speed = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
            grid.zone[c] = speed < stagnant_speed ? CellZone::kStagnant : CellZone::kFlowing;
          }
        }
      }
    }
    return grid;
  }

  void measure_bed(ZoneReport& report) const {
    const ZoneGrid& grid = report.grid;
    double occupied = 0.0, stagnant = 0.0;
    for (int k = 0; k < grid.nz; ++k) {
      for (int i = 0; i < grid.nx; ++i) {
        const std::size_t c = grid.index(i, 0, k);
        if (grid.zone[c] != CellZone::kStagnant && grid.zone[c] != CellZone::kFlowing) continue;
        occupied += grid.mass[c];
        if (grid.zone[c] == CellZone::kStagnant) stagnant += grid.mass[c];
        report.bed_height = std::max(report.bed_height, (k + 1) * cell_);
      }
    }
    report.stagnant_fraction = occupied > 0.0 ? stagnant / occupied : kNaN;
  }

  void measure_bands(ZoneReport& report, const ZoneOptions& options) const {
    const double frames = static_cast<double>(frames_);
    report.bands.resize(static_cast<std::size_t>(grid_.nz));
    for (int k = 0; k < grid_.nz; ++k) {
      const Sums& wall = wall_[static_cast<std::size_t>(k)];
      const Sums& centre = centre_[static_cast<std::size_t>(k)];
      ZoneBand& band = report.bands[static_cast<std::size_t>(k)];
      band.z_low = k * cell_;
      band.z_high = (k + 1) * cell_;
      band.wall_occupancy = frames > 0 ? wall.samples / frames : 0.0;
      band.centre_occupancy = frames > 0 ? centre.samples / frames : 0.0;
      band.wall_downward_velocity = wall.downward_velocity();
      band.centre_downward_velocity = centre.downward_velocity();
      // Where the hopper is narrower than three band widths the wall and centre bands would meet.
      const bool apart = hopper_.half_width_at(band.z_low) >= 1.5 * wall_band_;
      band.evaluated = apart && band.wall_occupancy >= options.min_occupancy &&
                       band.centre_occupancy >= options.min_occupancy &&
                       band.centre_downward_velocity >= report.stagnant_speed;
      band.index = band.evaluated ? band.wall_downward_velocity / band.centre_downward_velocity : kNaN;
    }
  }

  void decide(ZoneReport& report, const ZoneOptions& options) const {
    report.index = kNaN;
    if (report.mean_bodies_in_hopper < options.min_bodies) {
      report.verdict = FlowVerdict::kNotEnoughBodies;
      report.reason = "the hopper holds " + significant_text(report.mean_bodies_in_hopper, 4) +
                      " bodies per frame over the window, fewer than the " +
                      significant_text(options.min_bodies, 4) + " needed (--min-bodies)";
      return;
    }
    if (report.orifice_occupancy < options.min_occupancy ||
        !(report.orifice_velocity >= options.no_flow_speed)) {
      report.verdict = FlowVerdict::kNoFlow;
      report.reason = report.orifice_occupancy < options.min_occupancy
                          ? "no bodies above the orifice (" + significant_text(report.orifice_occupancy, 3) +
                                " per frame): an arch or an emptied centre"
                          : "orifice velocity " + significant_text(report.orifice_velocity, 3) +
                                " m/s is below " + significant_text(options.no_flow_speed, 3) + " m/s";
      return;
    }
    Sums wall, centre;
    for (std::size_t k = 0; k < report.bands.size(); ++k) {
      if (!report.bands[k].evaluated) continue;
      wall.mass += wall_[k].mass;
      wall.downward_momentum += wall_[k].downward_momentum;
      centre.mass += centre_[k].mass;
      centre.downward_momentum += centre_[k].downward_momentum;
      if (report.bands[k].index < options.mass_flow_threshold) report.core_height = report.bands[k].z_high;
    }
    if (centre.mass <= 0.0) {
      report.verdict = FlowVerdict::kNotEnoughBodies;
      report.reason = "no height band holds " + significant_text(options.min_occupancy, 3) +
                      " bodies per frame both next to the walls and on a flowing centre line";
      return;
    }
    // Pooled over the bands, so a band with few wall bodies cannot swing the result on its own.
    report.index = wall.downward_velocity() / centre.downward_velocity();
    const bool mass_flow = report.index >= options.mass_flow_threshold;
    report.verdict = mass_flow ? FlowVerdict::kMassFlow : FlowVerdict::kCoreFlow;
    report.reason = "index " + significant_text(report.index, 3) + (mass_flow ? " >= " : " < ") +
                    significant_text(options.mass_flow_threshold, 3);
  }

  ZoneHopper hopper_;
  double floor_z_;
  double cell_;
  double wall_band_;
  ZoneGrid grid_;
  std::vector<Sums> cells_;
  std::optional<ZoneGrid> grid_3d_;
  std::vector<Sums> cells_3d_;
  std::vector<Sums> wall_, centre_;
  Sums orifice_;
  std::size_t frames_ = 0;
  double bodies_in_hopper_ = 0.0;
};

// "1.7-2.7": start + length is 2.7000000000000002 in binary, and ten digits say what was asked for.
std::string window_text(const TimeWindow& window) {
  return significant_text(window.start, 10) + "-" + significant_text(window.end(), 10);
}

void check_options(const ZoneOptions& o) {
  const auto positive = [](const std::optional<double>& v) { return !v || (std::isfinite(*v) && *v > 0.0); };
  if (!(o.window_length >= 0.0) || !std::isfinite(o.window_length)) {
    throw RequestError("--window-length must be >= 0 s");
  }
  if (o.window_start && !std::isfinite(*o.window_start)) throw RequestError("--window-start must be finite");
  if (!positive(o.cell_size)) throw RequestError("--cell-size must be > 0 m");
  if (!positive(o.wall_band)) throw RequestError("--wall-band must be > 0 m");
  if (!(o.min_occupancy > 0.0)) throw RequestError("--min-occupancy must be > 0 bodies per frame");
  if (!(o.mass_flow_threshold > 0.0 && o.mass_flow_threshold <= 1.0)) {
    throw RequestError("--threshold must be in (0, 1]");
  }
  if (!(o.stagnant_fraction > 0.0 && o.stagnant_fraction < 1.0)) {
    throw RequestError("--stagnant-fraction must be in (0, 1)");
  }
  if (!(o.no_flow_speed > 0.0)) throw RequestError("--no-flow-speed must be > 0 m/s");
  if (!(o.min_bodies >= 1.0)) throw RequestError("--min-bodies must be >= 1");
}

double median_bounding_diameter(const ZoneFrame& frame) {
  std::vector<double> d;
  d.reserve(frame.bounding_radius.size());
  for (double r : frame.bounding_radius) d.push_back(2.0 * r);
  if (d.empty()) return kNaN;
  const auto middle = d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2);
  std::nth_element(d.begin(), middle, d.end());
  return *middle;
}

ZoneAccumulator make_accumulator(const ZoneFrame& first, const ZoneHopper& hopper,
                                 const ZoneOptions& options) {
  const double cell = options.cell_size ? *options.cell_size : median_bounding_diameter(first);
  if (!(cell > 0.0)) {
    throw RequestError(first.file.string() + ": no bodies to take the cell size from; give --cell-size");
  }
  if (cell > std::min(hopper.width, hopper.depth)) {
    throw RequestError("cell size " + significant_text(cell, 4) + " m is larger than the hopper (" +
                       significant_text(hopper.width, 4) + " x " + significant_text(hopper.depth, 4) + " m)");
  }
  return ZoneAccumulator(hopper, first.probe_floor_z, cell, options.wall_band.value_or(cell),
                         options.grid_3d);
}

void require_same_constant(const ZoneFrame& frame, const ZoneFrame& first, const char* name, double value,
                           double expected) {
  if (value != expected) {
    throw InputError(frame.file, std::string("field data '") + name + "' is " + shortest_text(value) +
                                     " but " + shortest_text(expected) + " in " + first.file.string() +
                                     "; it is a run constant");
  }
}

}  // namespace

std::string_view verdict_name(FlowVerdict verdict) {
  switch (verdict) {
    case FlowVerdict::kMassFlow:
      return "mass flow";
    case FlowVerdict::kCoreFlow:
      return "core flow";
    case FlowVerdict::kNoFlow:
      return "no flow";
    case FlowVerdict::kNotEnoughBodies:
      return "not enough bodies";
  }
  return "?";
}

std::array<double, 3> ZoneGrid::spacing() const {
  return {cell_size, ny == 1 ? depth : cell_size, cell_size};
}

CellZone ZoneReport::zone_at(const std::array<double, 3>& center) const {
  const double z = center[2] - probe_floor_z;
  const double x = center[0] - grid.origin[0];
  if (z < 0.0 || z >= grid.nz * grid.cell_size || x < 0.0 || x > grid.nx * grid.cell_size) {
    return CellZone::kOutside;
  }
  return grid.zone[grid.index(cell_of(x, grid.cell_size, grid.nx), 0, cell_of(z, grid.cell_size, grid.nz))];
}

ZoneReport analyse_zone_frames(const std::vector<ZoneFrame>& frames, const ZoneHopper& hopper,
                               const TimeWindow& window, const ZoneOptions& options) {
  check_options(options);
  if (frames.empty()) throw RequestError("no frames to analyse");
  ZoneAccumulator accumulator = make_accumulator(frames.front(), hopper, options);
  for (const ZoneFrame& frame : frames) {
    require_same_constant(frame, frames.front(), "probe_floor_z", frame.probe_floor_z,
                          frames.front().probe_floor_z);
    accumulator.add(frame);
  }
  ZoneReport report = accumulator.finish(options);
  report.window = window;
  for (const ZoneFrame& frame : frames) {
    report.frame_files.push_back(frame.file);
    report.frame_times.push_back(frame.time);
  }
  return report;
}

ZoneReport analyse_zones(const std::filesystem::path& run_dir, const ZoneRunInfo& info,
                         const ZoneOptions& options) {
  check_options(options);
  const RunCollection collection = read_run_collection(run_dir, options.unfinished);
  const auto& entries = collection.particle_frames;

  // The default start needs the gate time, which the frames carry; the first frame is read for it.
  const ZoneFrame first = read_listed_zone_frame(entries.front(), collection);
  if (std::abs(first.gate_open_end_time - info.gate_open_end) > kGateTimeTolerance) {
    throw InputError(info.run_json, "hopper.gate_open_end is " + shortest_text(info.gate_open_end) +
                                        " s but the frames say " + shortest_text(first.gate_open_end_time) +
                                        " s (" + first.file.string() + ")");
  }
  TimeWindow window;
  window.start = options.window_start.value_or(first.gate_open_end_time + 0.5);
  window.length = options.window_length;
  const double first_time = entries.front().time, last_time = entries.back().time;
  if (window.start < first_time - kTimeTolerance || window.end() > last_time + kTimeTolerance) {
    throw RequestError("window " + window_text(window) + " s is not covered by the frames of " +
                       collection.pvd.string() + " (t = " + shortest_text(first_time) + " to " +
                       shortest_text(last_time) + " s)");
  }

  std::optional<ZoneAccumulator> accumulator;
  std::vector<std::filesystem::path> files;
  std::vector<double> times;
  for (const FrameEntry& entry : entries) {
    if (!window.contains(entry.time)) continue;
    const ZoneFrame frame = read_listed_zone_frame(entry, collection);
    require_same_constant(frame, first, "probe_floor_z", frame.probe_floor_z, first.probe_floor_z);
    require_same_constant(frame, first, "gate_open_end_time", frame.gate_open_end_time,
                          first.gate_open_end_time);
    // The cell size comes from the run's first frame, which holds the whole fill, so a window over an
    // emptied hopper still gets a grid (and a "not enough bodies" result rather than an error).
    if (!accumulator) accumulator.emplace(make_accumulator(first, info.hopper, options));
    accumulator->add(frame);
    files.push_back(frame.file);
    times.push_back(frame.time);
  }
  if (!accumulator) {
    throw RequestError("window " + window_text(window) + " s holds no frame of " + collection.pvd.string());
  }
  ZoneReport report = accumulator->finish(options);
  report.run_dir = run_dir;
  report.window = window;
  report.frame_files = std::move(files);
  report.frame_times = std::move(times);
  return report;
}

std::string zones_result_line(const ZoneReport& report) {
  std::string line =
      "zones result: " + std::string(verdict_name(report.verdict)) + " (" + report.reason + ")";
  if (report.verdict == FlowVerdict::kMassFlow || report.verdict == FlowVerdict::kCoreFlow ||
      report.verdict == FlowVerdict::kNoFlow) {
    line += ", stagnant " + significant_text(100.0 * report.stagnant_fraction, 3) + " % of the bed";
    if (report.verdict != FlowVerdict::kNoFlow) {
      line += ", core height " + significant_text(report.core_height, 3) + " m";
    }
    line += " of a " + significant_text(report.bed_height, 3) + " m bed";
  }
  line += ", orifice velocity " + significant_text(report.orifice_velocity, 3) + " m/s, " +
          significant_text(report.mean_bodies_in_hopper, 5) + " bodies in the hopper; window " +
          window_text(report.window) + " s (" + std::to_string(report.frame_times.size()) +
          " frames), cell " + significant_text(report.cell_size, 4) + " m";
  return line;
}

}  // namespace polydem
