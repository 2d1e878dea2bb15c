#include "polydem_post/time_window.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "polydem_post/errors.hpp"
#include "polydem_post/number_text.hpp"

namespace polydem {

namespace {

std::string window_text(const TimeWindow& window) {
  return significant_text(window.start, 6) + "-" + significant_text(window.end(), 6) + " s";
}

}  // namespace

LineFit fit_line(std::span<const double> time, std::span<const double> value, const TimeWindow& window,
                 std::string_view source) {
  const std::string where = std::string(source);
  if (time.size() != value.size()) {
    throw std::invalid_argument("fit_line: " + std::to_string(time.size()) + " times but " +
                                std::to_string(value.size()) + " values");
  }
  if (time.empty()) throw RequestError(where + ": no samples to fit");
  if (window.start < time.front() - kTimeTolerance || window.end() > time.back() + kTimeTolerance) {
    throw RequestError("the fit window " + window_text(window) + " reaches outside the " + where + " (" +
                       significant_text(time.front(), 6) + "-" + significant_text(time.back(), 6) + " s)");
  }

  // Centred sums: the textbook sum-of-products form loses digits to cancellation once t is large
  // compared with the window, the centred form does not.
  double time_sum = 0.0;
  double value_sum = 0.0;
  std::size_t samples = 0;
  for (std::size_t i = 0; i < time.size(); ++i) {
    if (!window.contains(time[i])) continue;
    time_sum += time[i];
    value_sum += value[i];
    ++samples;
  }
  if (samples < 3) {
    throw RequestError("only " + std::to_string(samples) + " " + where + " lie in the fit window " +
                       window_text(window) + "; a least-squares slope needs at least 3");
  }
  const double time_mean = time_sum / static_cast<double>(samples);
  const double value_mean = value_sum / static_cast<double>(samples);
  double covariance = 0.0;
  double variance = 0.0;
  double value_variance = 0.0;
  for (std::size_t i = 0; i < time.size(); ++i) {
    if (!window.contains(time[i])) continue;
    const double dt = time[i] - time_mean;
    covariance += dt * (value[i] - value_mean);
    variance += dt * dt;
    value_variance += (value[i] - value_mean) * (value[i] - value_mean);
  }
  if (variance == 0.0) {
    throw RequestError("the " + where + " in the fit window " + window_text(window) + " all share one time");
  }
  LineFit fit{covariance / variance, samples};
  double residual_sum = 0.0;
  for (std::size_t i = 0; i < time.size(); ++i) {
    if (!window.contains(time[i])) continue;
    const double residual = value[i] - (value_mean + fit.slope * (time[i] - time_mean));
    residual_sum += residual * residual;
  }
  fit.rms_residual = std::sqrt(residual_sum / static_cast<double>(samples));
  fit.r_squared = value_variance > 0.0 ? covariance * covariance / (variance * value_variance)
                                       : std::numeric_limits<double>::quiet_NaN();
  return fit;
}

}  // namespace polydem
