#include "polydem_post/discharge_steadiness.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "polydem_post/errors.hpp"
#include "polydem_post/number_text.hpp"

namespace polydem {

double Steadiness::counting_level() const {
  return mean_bin_bodies > 0.0 ? 1.0 / std::sqrt(mean_bin_bodies) : 0.0;
}

namespace {

// The mass.csv row nearest to `time`, which must lie within `slack` of it (of rows at one time, possible
// after a restart, the last).
std::size_t row_at(const MassCsv& csv, double time, double slack) {
  auto it = std::lower_bound(csv.time.begin(), csv.time.end(), time - slack);
  std::size_t best = csv.time.size();
  for (; it != csv.time.end() && *it <= time + slack; ++it) {
    const auto row = static_cast<std::size_t>(it - csv.time.begin());
    if (best == csv.time.size() || std::abs(*it - time) <= std::abs(csv.time[best] - time)) best = row;
  }
  if (best == csv.time.size()) {
    throw RequestError(csv.file.string() + ": no row within " + significant_text(slack, 3) +
                       " s of t = " + shortest_text(time) +
                       " s, a bin edge of the steadiness (the record is too coarse for tau, or ends before)");
  }
  return best;
}

}  // namespace

Steadiness discharge_steadiness(const MassCsv& csv, const TimeWindow& window, double initial_mass,
                                const SteadinessOptions& options) {
  if (!(options.tau > 0.0))
    throw RequestError("the steadiness bin length tau must be a positive number of s");
  if (!(options.floor_fraction >= 0.0 && options.floor_fraction < 1.0))
    throw RequestError("the steadiness floor must be a fraction of the fill in [0, 1)");
  if (options.min_bins < 3) throw RequestError("the steadiness needs at least 3 bins");
  if (csv.time.empty()) throw RequestError(csv.file.string() + ": no rows for the steadiness");
  // The window may reach past the record's end when the floor comes first (a hopper that empties).
  const auto outside = [&](double edge) {
    return edge < csv.time.front() - kTimeTolerance || edge > csv.time.back() + kTimeTolerance;
  };
  const auto refuse_window = [&] {
    throw RequestError(csv.file.string() + ": the steadiness window " + shortest_text(window.start) + "-" +
                       shortest_text(window.end()) + " s reaches outside the record (" +
                       shortest_text(csv.time.front()) + "-" + shortest_text(csv.time.back()) + " s)");
  };
  if (outside(window.start)) refuse_window();
  const double slack = options.tau / 100.0;
  // Whole bins only; the small tolerance keeps a window of exactly K tau from losing its last bin.
  const auto whole = static_cast<std::size_t>(std::floor(window.length / options.tau + 1e-9));
  const double floor = options.floor_fraction * initial_mass;
  std::vector<double> mass;
  std::vector<double> bodies;
  std::size_t previous = row_at(csv, window.start, slack);
  for (std::size_t k = 1; k <= whole; ++k) {
    const double edge = window.start + static_cast<double>(k) * options.tau;
    if (outside(edge)) refuse_window();
    const std::size_t row = row_at(csv, edge, slack);
    mass.push_back(csv.mass_in_hopper[previous] - csv.mass_in_hopper[row]);
    bodies.push_back(static_cast<double>(csv.bodies_in_hopper[previous] - csv.bodies_in_hopper[row]));
    previous = row;
    // The bin that crosses the floor is the last one counted.
    if (csv.mass_in_hopper[row] < floor) break;
  }
  Steadiness s;
  s.bins = mass.size();
  s.tau = options.tau;
  s.window = TimeWindow{window.start, static_cast<double>(s.bins) * options.tau};
  if (s.bins < options.min_bins) {
    throw RequestError(csv.file.string() + ": " + std::to_string(s.bins) + " bins of " +
                       shortest_text(options.tau) + " s from t = " + shortest_text(window.start) +
                       " s before the hopper holds less than " + shortest_text(options.floor_fraction) +
                       " of its fill (at least " + std::to_string(options.min_bins) + " needed)");
  }
  double total = 0.0, count = 0.0, squares = 0.0;
  for (std::size_t k = 0; k < s.bins; ++k) total += mass[k], count += bodies[k];
  for (std::size_t k = 0; k + 1 < s.bins; ++k) squares += (mass[k + 1] - mass[k]) * (mass[k + 1] - mass[k]);
  s.mean_bin_mass = total / static_cast<double>(s.bins);
  s.mean_bin_bodies = count / static_cast<double>(s.bins);
  if (!(s.mean_bin_mass > 0.0)) {
    throw RequestError(csv.file.string() + ": no mass discharged from t = " + shortest_text(window.start) +
                       " to " + shortest_text(s.window.end()) + " s, so no steadiness");
  }
  s.allan_relative = std::sqrt(squares / (2.0 * static_cast<double>(s.bins - 1))) / s.mean_bin_mass;
  return s;
}

}  // namespace polydem
