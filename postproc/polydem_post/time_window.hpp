// Times in postproc come from several files (the collection's text, the frames' binary field data,
// mass.csv's text); two times are "the same" when they agree within kTimeTolerance, which is far below
// any time step a DEM run uses and far above the rounding of a time written with enough digits.
#pragma once

#include <cstddef>
#include <limits>
#include <span>
#include <string_view>

namespace polydem {

inline constexpr double kTimeTolerance = 1e-9;  // s

inline bool same_time(double a, double b) {
  return a - b <= kTimeTolerance && b - a <= kTimeTolerance;
}

// The closed interval [start, start + length], widened by kTimeTolerance at both ends so that a sample
// written at exactly the end time is not lost to rounding in start + length.
struct TimeWindow {
  double start = 0.0;   // s
  double length = 0.0;  // s

  double end() const { return start + length; }
  bool contains(double time) const {
    return time >= start - kTimeTolerance && time <= end() + kTimeTolerance;
  }
};

struct LineFit {
  double slope = 0.0;       // value unit per second
  std::size_t samples = 0;  // samples inside the window that the fit used
  // How straight the samples are: the coefficient of determination (1 for a straight line; NaN when the
  // values do not vary, where the line is flat and exact) and the r.m.s. distance of the samples from
  // the line, in the value's unit.
  double r_squared = 0.0;
  double rms_residual = 0.0;
};

// Ordinary least-squares line through the samples (time[i], value[i]) whose time lies in the window.
// `time` must be ascending. Throws RequestError, naming `source`, when the window reaches outside the
// sampled times (the fit would quietly cover a shorter span) or holds fewer than three samples (two
// always fit exactly, so the slope would say nothing about how straight the curve is).
LineFit fit_line(std::span<const double> time, std::span<const double> value, const TimeWindow& window,
                 std::string_view source);

}  // namespace polydem
