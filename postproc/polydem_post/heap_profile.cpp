#include "polydem_post/heap_profile.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <map>
#include <sstream>

#include "polydem_post/archived_run.hpp"
#include "polydem_post/errors.hpp"
#include "polydem_post/hopper_mass.hpp"
#include "polydem_post/number_text.hpp"
#include "polydem_post/study_results.hpp"
#include "polydem_post/zone_table.hpp"

namespace polydem {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPi = 3.14159265358979323846;
// A requested time matches a frame when it agrees with run.pvd's (text) timestep to this, relative.
constexpr double kFrameTimeRelativeTolerance = 1e-6;
constexpr std::size_t kMinFittedRows = 3;  // two points always lie on a line

// A CSV field: the exact number, or empty for NaN (not measured).
std::string number(double value) {
  return std::isfinite(value) ? shortest_text(value) : std::string();
}

double median(std::vector<double> values) {
  if (values.empty()) return kNaN;
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

// How many columns of `width` fit in `length`; a width that is the length's divisor but for rounding
// (0.025000000000000001 m in 0.125 m) still fits whole.
int whole_columns(double length, double width) {
  return static_cast<int>(std::floor(length / width * (1.0 + 1e-9)));
}

void check_options(const HeapOptions& o) {
  if (o.column_width && !(*o.column_width > 0.0 && std::isfinite(*o.column_width))) {
    throw RequestError("--column-width must be a finite length > 0 m");
  }
  if (o.wall_clearance && !(*o.wall_clearance >= 0.0 && std::isfinite(*o.wall_clearance))) {
    throw RequestError("--wall-clearance must be a finite length >= 0 m");
  }
}

// Least-squares line through (x, y) with centred sums; slope and r^2 (NaN when y does not vary).
void fit_line(const std::vector<double>& x, const std::vector<double>& y, double& slope, double& r2) {
  const double n = static_cast<double>(x.size());
  double mx = 0.0, my = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    mx += x[i];
    my += y[i];
  }
  mx /= n;
  my /= n;
  double sxx = 0.0, sxy = 0.0, syy = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
    syy += (y[i] - my) * (y[i] - my);
  }
  slope = sxy / sxx;
  r2 = syy > 0.0 ? sxy * sxy / (sxx * syy) : kNaN;
}

void fit_side(HeapSide& side) {
  std::vector<double> x, y;
  for (std::size_t r = 0; r < side.distance.size(); ++r) {
    if (!side.fitted[r]) continue;
    x.push_back(side.distance[r]);
    y.push_back(side.height[r]);
  }
  side.angle_deg = kNaN;
  side.r2 = kNaN;
  if (x.size() < kMinFittedRows) {
    side.reason = std::to_string(x.size()) + " row" + (x.size() == 1 ? "" : "s") +
                  " of columns with bodies between the orifice edge and the row at the side wall; the "
                  "angle needs " +
                  std::to_string(kMinFittedRows);
    return;
  }
  double slope = 0.0;
  fit_line(x, y, slope, side.r2);
  side.angle_deg = std::atan(slope) * 180.0 / kPi;
  side.measured = true;
}

}  // namespace

HeapReport analyse_heap_frame(const ZoneFrame& frame, const ZoneHopper& hopper, const HeapOptions& options) {
  check_options(options);
  if (hopper.hopper_angle_deg != 0.0) {
    throw RequestError(
        "the heap is measured on a flat bottom (hopper.hopper_angle_deg = 0); this hopper's "
        "walls rise at " +
        shortest_text(hopper.hopper_angle_deg) + " degrees");
  }
  HeapReport report;
  report.frame_file = frame.file;
  report.time = frame.time;
  report.hopper = hopper;

  std::vector<std::size_t> inside;
  std::vector<double> diameters;
  for (std::size_t b = 0; b < frame.id.size(); ++b) {
    if (is_discharged(frame.center[b][2], frame.bounding_radius[b], frame.probe_floor_z)) continue;
    inside.push_back(b);
    diameters.push_back(2.0 * frame.bounding_radius[b]);
  }
  report.bodies_in_hopper = inside.size();

  const double width = options.column_width ? *options.column_width : median(diameters);
  report.column_width = width;
  report.wall_clearance = options.wall_clearance.value_or(width);
  report.mean_angle_deg = kNaN;
  report.minus_x.sign = -1;
  report.plus_x.sign = 1;
  if (inside.empty()) {
    for (HeapSide* side : {&report.minus_x, &report.plus_x}) {
      side->angle_deg = side->r2 = side->wall_height = kNaN;
      side->reason = "no body in the hopper";
    }
    return report;
  }
  if (width > std::min(hopper.width, hopper.depth) / 2.0) {
    throw RequestError("a column width of " + shortest_text(width) + " m leaves no profile in a hopper " +
                       shortest_text(hopper.width) + " m x " + shortest_text(hopper.depth) + " m");
  }

  // Columns laid from the walls inwards, so the row at each side wall is exactly against it.
  const int rows_per_side = whole_columns((hopper.width - hopper.orifice_width) / 2.0, width);
  const int columns = whole_columns(hopper.depth, width);
  std::vector<int> profile_columns;
  for (int j = 0; j < columns; ++j) {
    const double low = j * width, high = (j + 1) * width;  // from the front wall, y = -depth / 2
    const double slack = 1e-9 * hopper.depth;
    if (low >= report.wall_clearance - slack && high <= hopper.depth - report.wall_clearance + slack) {
      profile_columns.push_back(j);
    }
  }
  report.profile_columns = static_cast<int>(profile_columns.size());
  if (profile_columns.empty()) {
    throw RequestError("a wall clearance of " + shortest_text(report.wall_clearance) +
                       " m leaves no column of width " + shortest_text(width) +
                       " m between the front and "
                       "back walls, " +
                       shortest_text(hopper.depth) + " m apart");
  }

  for (HeapSide* side : {&report.minus_x, &report.plus_x}) {
    // Row r counts from the side wall: its centre is at |x| = width / 2 - (r + 1/2) width.
    std::vector<std::vector<double>> surface(rows_per_side, std::vector<double>(columns, 0.0));
    for (std::size_t b : inside) {
      // A centre pressed a little past a wall (the contact's overlap) belongs to the row against it.
      const double from_wall = std::max(0.0, hopper.width / 2.0 - side->sign * frame.center[b][0]);
      const double from_front = std::max(0.0, frame.center[b][1] + hopper.depth / 2.0);
      const auto r = static_cast<std::size_t>(from_wall / width);
      const auto j = static_cast<std::size_t>(from_front / width);
      if (r >= surface.size() || j >= static_cast<std::size_t>(columns)) continue;
      const double top = frame.center[b][2] + frame.bounding_radius[b] - frame.probe_floor_z;
      surface[r][j] = std::max(surface[r][j], top);
    }
    // Ascending distance from the centre line: the row nearest the orifice first, the wall row last.
    for (int r = rows_per_side - 1; r >= 0; --r) {
      std::vector<double> sample;
      for (int j : profile_columns) sample.push_back(surface[r][j]);
      side->distance.push_back(hopper.width / 2.0 - (r + 0.5) * width);
      side->height.push_back(median(sample));
      side->fitted.push_back(r != 0 && side->height.back() > 0.0);
    }
    side->wall_height = rows_per_side > 0 ? side->height.back() : kNaN;
    fit_side(*side);
  }
  const bool minus = report.minus_x.measured, plus = report.plus_x.measured;
  if (minus && plus) {
    report.mean_angle_deg = 0.5 * (report.minus_x.angle_deg + report.plus_x.angle_deg);
  } else if (minus || plus) {
    report.mean_angle_deg = minus ? report.minus_x.angle_deg : report.plus_x.angle_deg;
  }
  return report;
}

HeapReport analyse_heap(const std::filesystem::path& run_dir, const ZoneRunInfo& info,
                        const HeapOptions& options) {
  check_options(options);
  const RunCollection collection = read_run_collection(run_dir, options.unfinished);
  const auto& entries = collection.particle_frames;
  const FrameEntry* chosen = &entries.back();
  if (options.time) {
    const double t = *options.time;
    const auto nearest =
        std::min_element(entries.begin(), entries.end(), [t](const FrameEntry& a, const FrameEntry& b) {
          return std::abs(a.time - t) < std::abs(b.time - t);
        });
    if (std::abs(nearest->time - t) > kFrameTimeRelativeTolerance * std::max(1.0, std::abs(t))) {
      std::string near = shortest_text(nearest->time) + " s";
      if (nearest != entries.begin()) near = shortest_text(std::prev(nearest)->time) + " s, " + near;
      if (std::next(nearest) != entries.end()) near += ", " + shortest_text(std::next(nearest)->time) + " s";
      throw RequestError("no frame of " + collection.pvd.string() + " at t = " + shortest_text(t) +
                         " s; the nearest are at " + near);
    }
    chosen = &*nearest;
  }
  HeapReport report = analyse_heap_frame(read_listed_zone_frame(*chosen, collection), info.hopper, options);
  report.run_dir = run_dir;
  return report;
}

std::vector<HeapReport> analyse_heap_series(const std::filesystem::path& run_dir, const ZoneRunInfo& info,
                                            const HeapOptions& options, double from) {
  check_options(options);
  const RunCollection collection = read_run_collection(run_dir, options.unfinished);
  std::vector<HeapReport> series;
  for (const FrameEntry& entry : collection.particle_frames) {
    if (entry.time < from - kFrameTimeRelativeTolerance * std::max(1.0, std::abs(from))) continue;
    series.push_back(analyse_heap_frame(read_listed_zone_frame(entry, collection), info.hopper, options));
    series.back().run_dir = run_dir;
  }
  if (series.empty()) {
    throw RequestError("no frame of " + collection.pvd.string() + " at or after t = " + shortest_text(from) +
                       " s; the last is at " + shortest_text(collection.particle_frames.back().time) + " s");
  }
  return series;
}

std::string heap_series_csv(const std::vector<HeapReport>& series) {
  std::ostringstream csv;
  csv << "time_s,bodies_in_hopper,minus_x_deg,plus_x_deg,drained_angle_deg,minus_x_wall_height_m,"
         "plus_x_wall_height_m\n";
  for (const HeapReport& r : series) {
    csv << shortest_text(r.time) << ',' << r.bodies_in_hopper << ','
        << (r.minus_x.measured ? shortest_text(r.minus_x.angle_deg) : "") << ','
        << (r.plus_x.measured ? shortest_text(r.plus_x.angle_deg) : "") << ',' << number(r.mean_angle_deg)
        << ',' << number(r.minus_x.wall_height) << ',' << number(r.plus_x.wall_height) << '\n';
  }
  return csv.str();
}

std::string heap_result_line(const HeapReport& report) {
  std::ostringstream line;
  line << "heap result: t = " << shortest_text(report.time) << " s, " << report.bodies_in_hopper
       << " bodies in the hopper";
  if (report.bodies_in_hopper > 0) {
    line << ", columns " << significant_text(report.column_width, 3) << " m (" << report.profile_columns
         << " per row, " << significant_text(report.wall_clearance, 3) << " m from the front and back walls)";
  }
  for (const HeapSide* side : {&report.minus_x, &report.plus_x}) {
    line << "; " << (side->sign < 0 ? "-x" : "+x") << " side ";
    if (side->measured) {
      line << significant_text(side->angle_deg, 3) << " deg (r2 " << significant_text(side->r2, 3) << ", "
           << std::count(side->fitted.begin(), side->fitted.end(), true) << " rows, "
           << significant_text(side->wall_height, 3) << " m at the wall)";
    } else {
      line << "not measured: " << side->reason;
    }
  }
  if (std::isfinite(report.mean_angle_deg)) {
    line << "; drained angle " << significant_text(report.mean_angle_deg, 3) << " deg";
  }
  return line.str();
}

std::string heap_profile_csv(const HeapReport& report) {
  std::ostringstream csv;
  csv << "side,distance_m,height_m,fitted\n";
  for (const HeapSide* side : {&report.minus_x, &report.plus_x}) {
    for (std::size_t r = 0; r < side->distance.size(); ++r) {
      csv << (side->sign < 0 ? "-x" : "+x") << ',' << shortest_text(side->distance[r]) << ','
          << shortest_text(side->height[r]) << ',' << (side->fitted[r] ? 1 : 0) << '\n';
    }
  }
  return csv.str();
}

namespace {

std::string angle_text(const HeapSide& side) {
  return side.measured ? significant_text(side.angle_deg, 3) : "";
}

}  // namespace

namespace {

double heap_number(const nlohmann::json& row, const char* key, const std::filesystem::path& file) {
  return archived_row_number(row, "heap", key, file);
}

HeapReport heap_report_from_archive(const nlohmann::json& row, const std::filesystem::path& run_dir) {
  const std::filesystem::path file = run_dir / kArchiveJsonName;
  if (!row.is_object()) throw InputError(file, "holds no heap row, and the run's frames are not kept");
  HeapReport r;
  r.run_dir = run_dir;
  r.time = heap_number(row, "time_s", file);
  r.bodies_in_hopper = archived_row_count(row, "heap", "bodies_in_hopper", file, 1e12);
  r.column_width = heap_number(row, "column_width_m", file);
  r.mean_angle_deg = heap_number(row, "drained_angle_deg", file);
  for (HeapSide* side : {&r.minus_x, &r.plus_x}) {
    const bool minus = side == &r.minus_x;
    side->sign = minus ? -1 : 1;
    side->angle_deg = heap_number(row, minus ? "minus_x_deg" : "plus_x_deg", file);
    side->measured = std::isfinite(side->angle_deg);
    side->wall_height = heap_number(row, minus ? "minus_x_wall_height_m" : "plus_x_wall_height_m", file);
  }
  return r;
}

}  // namespace

nlohmann::json heap_archive_row(const HeapReport& r) {
  const auto value = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
  return {{"time_s", r.time},
          {"bodies_in_hopper", r.bodies_in_hopper},
          {"column_width_m", value(r.column_width)},
          {"minus_x_deg", r.minus_x.measured ? value(r.minus_x.angle_deg) : nlohmann::json(nullptr)},
          {"plus_x_deg", r.plus_x.measured ? value(r.plus_x.angle_deg) : nlohmann::json(nullptr)},
          {"drained_angle_deg", value(r.mean_angle_deg)},
          {"minus_x_wall_height_m", value(r.minus_x.wall_height)},
          {"plus_x_wall_height_m", value(r.plus_x.wall_height)}};
}

std::vector<HeapTableEntry> build_heap_table(const std::filesystem::path& results_dir,
                                             const HeapOptions& options,
                                             std::vector<std::filesystem::path>& skipped) {
  std::vector<HeapTableEntry> entries;
  std::map<std::pair<std::string, int>, std::filesystem::path> seen;
  for (const auto& run_dir : run_directories(results_dir)) {
    const ZoneRunInfo info = read_zone_run_info(run_dir);
    if (info.hopper.hopper_angle_deg != 0.0) {
      skipped.push_back(run_dir);
      continue;
    }
    require_finished(info);
    HeapTableEntry entry;
    entry.run_dir = run_dir;
    entry.design = info.design;
    entry.row = info.shape + (info.polyhedral() && info.contact_points == 1 ? " #1" : "");
    const auto [previous, inserted] = seen.try_emplace({entry.row, entry.design}, run_dir);
    if (!inserted) {
      throw InputError(run_dir, "is design " + std::to_string(entry.design) + ", " + entry.row + " like " +
                                    previous->second.string() + "; a table row takes one run");
    }
    if (is_archived_run(run_dir)) {
      if (options.column_width || options.wall_clearance) {
        throw RequestError(run_dir.string() +
                           ": an archived run keeps its heap row for the default column width and wall "
                           "clearance only; its frames are not kept to measure again");
      }
      entry.archived = true;
      entry.report = heap_report_from_archive(read_archived_run(read_run_info(run_dir)).heap, run_dir);
    } else {
      entry.report = analyse_heap(run_dir, info, options);
    }
    entries.push_back(std::move(entry));
  }
  if (entries.empty()) {
    throw InputError(results_dir,
                     "holds no flat-bottom run directory (a subdirectory with run.json and "
                     "hopper.hopper_angle_deg = 0)");
  }
  std::sort(entries.begin(), entries.end(), [](const HeapTableEntry& a, const HeapTableEntry& b) {
    if (a.design != b.design) return a.design < b.design;
    const std::size_t ra = zone_row_rank(a.row), rb = zone_row_rank(b.row);
    return ra != rb ? ra < rb : a.row < b.row;
  });
  return entries;
}

std::string heap_table_markdown(const std::vector<HeapTableEntry>& entries) {
  std::ostringstream md;
  md << "| design | shape | t, s | bodies left | -x side, deg | +x side, deg | drained angle, deg | "
        "height at the side walls, m |\n|---|---|---|---|---|---|---|---|\n";
  for (const HeapTableEntry& e : entries) {
    const HeapReport& r = e.report;
    md << "| " << e.design << " | " << e.row << " | " << significant_text(r.time, 4) << " | "
       << r.bodies_in_hopper << " | " << (r.minus_x.measured ? angle_text(r.minus_x) : "-") << " | "
       << (r.plus_x.measured ? angle_text(r.plus_x) : "-") << " | "
       << (std::isfinite(r.mean_angle_deg) ? significant_text(r.mean_angle_deg, 3) : "-") << " | ";
    if (r.bodies_in_hopper > 0) {
      md << significant_text(r.minus_x.wall_height, 3) << ", " << significant_text(r.plus_x.wall_height, 3);
    } else {
      md << "empty";
    }
    md << " |\n";
  }
  const auto archived =
      std::count_if(entries.begin(), entries.end(), [](const HeapTableEntry& e) { return e.archived; });
  if (archived > 0) {
    md << "\n"
       << archived << " of the rows are from archived runs: measured from their last frame, with the "
       << "default column width and wall clearance, when they were archived.\n";
  }
  return md.str();
}

std::string heap_table_csv(const std::vector<HeapTableEntry>& entries) {
  std::ostringstream csv;
  csv << "run,design,shape,time_s,bodies_in_hopper,column_width_m,minus_x_deg,plus_x_deg,drained_angle_deg,"
         "minus_x_wall_height_m,plus_x_wall_height_m\n";
  for (const HeapTableEntry& e : entries) {
    const HeapReport& r = e.report;
    csv << e.run_dir.filename().string() << ',' << e.design << ',' << e.row << ',' << shortest_text(r.time)
        << ',' << r.bodies_in_hopper << ',' << number(r.column_width) << ','
        << (r.minus_x.measured ? shortest_text(r.minus_x.angle_deg) : "") << ','
        << (r.plus_x.measured ? shortest_text(r.plus_x.angle_deg) : "") << ',' << number(r.mean_angle_deg)
        << ',' << number(r.minus_x.wall_height) << ',' << number(r.plus_x.wall_height) << '\n';
  }
  return csv.str();
}

}  // namespace polydem
