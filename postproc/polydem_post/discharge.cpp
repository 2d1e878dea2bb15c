#include "polydem_post/discharge.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "polydem_post/errors.hpp"
#include "polydem_post/number_text.hpp"

namespace polydem {

namespace {

// The row of `csv` nearest to `time` among those within kTimeTolerance of it.
std::optional<std::size_t> row_at(const MassCsv& csv, double time) {
  auto row = std::lower_bound(csv.time.begin(), csv.time.end(), time - kTimeTolerance);
  std::optional<std::size_t> best;
  for (; row != csv.time.end() && same_time(*row, time); ++row) {
    const auto index = static_cast<std::size_t>(row - csv.time.begin());
    if (!best || std::abs(*row - time) < std::abs(csv.time[*best] - time)) best = index;
  }
  return best;
}

std::size_t residual_frame(const HopperSeries& series, std::optional<double> residual_time) {
  if (!residual_time) return series.time.size() - 1;
  const auto after =
      std::lower_bound(series.time.begin(), series.time.end(), *residual_time - kTimeTolerance);
  if (after != series.time.end() && same_time(*after, *residual_time)) {
    return static_cast<std::size_t>(after - series.time.begin());
  }
  std::string nearest;
  if (after != series.time.begin()) nearest += shortest_text(*(after - 1)) + " s";
  if (after != series.time.end()) nearest += (nearest.empty() ? "" : " and ") + shortest_text(*after) + " s";
  throw RequestError("no frame at the residual time " + shortest_text(*residual_time) +
                     " s (nearest frames: " + nearest + "); --residual-time must be a frame time");
}

std::string g(double value, int digits) {
  return significant_text(value, digits);
}

}  // namespace

double DischargeReport::residual_fraction() const {
  return initial_mass > 0.0 ? residual_mass / initial_mass : std::numeric_limits<double>::quiet_NaN();
}

MassCsvCheck check_against_mass_csv(const HopperSeries& series, const MassCsv& csv, double tolerance) {
  MassCsvCheck check;
  check.tolerance = tolerance;
  check.row_of_frame.reserve(series.time.size());
  bool any_matched = false;
  for (std::size_t frame = 0; frame < series.time.size(); ++frame) {
    const auto row = row_at(csv, series.time[frame]);
    check.row_of_frame.push_back(row);
    if (!row) {
      ++check.unmatched_frames;
      continue;
    }
    const double dm = std::abs(series.mass_in_hopper[frame] - csv.mass_in_hopper[*row]);
    if (!any_matched || dm > check.max_abs_dm) {
      check.max_abs_dm = dm;
      check.time_of_max_abs_dm = series.time[frame];
      any_matched = true;
    }
    if (series.bodies_in_hopper[frame] != csv.bodies_in_hopper[*row]) ++check.body_count_mismatches;
  }
  return check;
}

DischargeReport analyse_discharge(const HopperSeries& series, const MassCsv& csv,
                                  const DischargeOptions& options) {
  if (!(options.window_length > 0.0) || !std::isfinite(options.window_length)) {
    throw RequestError("the window length must be a positive number of seconds, not " +
                       shortest_text(options.window_length));
  }
  if (!(options.tolerance >= 0.0)) {
    throw RequestError("the tolerance must be zero or more kg, not " + shortest_text(options.tolerance));
  }
  if (series.time.empty()) throw RequestError("the run has no frames");

  DischargeReport report;
  report.window = TimeWindow{options.window_start.value_or(series.gate_open_end_time), options.window_length};
  report.frames = series.time.size();
  report.frames_fit = fit_line(series.time, series.mass_in_hopper, report.window, "frames");
  report.mass_csv_fit = fit_line(csv.time, csv.mass_in_hopper, report.window, "mass.csv rows");
  const std::size_t residual = residual_frame(series, options.residual_time);
  report.residual_time = series.time[residual];
  report.residual_mass = series.mass_in_hopper[residual];
  report.initial_mass = series.initial_mass;
  report.check = check_against_mass_csv(series, csv, options.tolerance);
  return report;
}

std::string discharge_result_line(const DischargeReport& report) {
  std::string line =
      "design result: discharge rate " + g(report.rate(), 4) + " kg/s (window " + g(report.window.start, 6) +
      "-" + g(report.window.end(), 6) + " s, " + std::to_string(report.frames_fit.samples) +
      " frames; mass.csv " + g(report.mass_csv_rate(), 4) + " kg/s from " +
      std::to_string(report.mass_csv_fit.samples) + " rows), residual " + g(report.residual_mass, 4) + " kg";
  if (std::isnan(report.residual_fraction())) {
    line += " (initial mass " + g(report.initial_mass, 4) + " kg)";
  } else {
    line += " (" + g(100.0 * report.residual_fraction(), 3) + " % of " + g(report.initial_mass, 4) + " kg)";
  }
  line += " at t = " + g(report.residual_time, 6) + " s, ";

  const MassCsvCheck& check = report.check;
  const std::size_t matched = report.frames - check.unmatched_frames;
  if (check.agrees()) {
    return line + "frames vs mass.csv max |dm| = " + g(check.max_abs_dm, 3) + " kg over " +
           std::to_string(matched) + " frames";
  }
  line += "frames vs mass.csv DISAGREE:";
  if (matched > 0) {
    line += " max |dm| = " + g(check.max_abs_dm, 3) + " kg at t = " + g(check.time_of_max_abs_dm, 6) +
            " s (tolerance " + g(check.tolerance, 3) + " kg) over " + std::to_string(matched) + " frames";
  }
  if (check.unmatched_frames > 0) {
    line += (matched > 0 ? "," : "") + std::string(" ") + std::to_string(check.unmatched_frames) + " of " +
            std::to_string(report.frames) + " frames have no mass.csv row at their time";
  }
  if (check.body_count_mismatches > 0) {
    line += ", " + std::to_string(check.body_count_mismatches) + " frames have another bodies_in_hopper";
  }
  return line;
}

}  // namespace polydem
