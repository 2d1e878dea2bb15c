// One normal impact measured in a running solver, shared by the linear-law and Hertz impact tests: the
// rebound speed ratio and the contact duration, taken between the interpolated zero crossings of the gap
// so that it is not quantised to the time step.
#pragma once

#include "polydem/solver.hpp"

namespace polydem::test {

struct ImpactResult {
  double restitution;
  double duration;  // s
};

// Steps until the bodies separate (at most 100000 steps). `gap` is their surface distance (negative in
// contact), `approach_speed` their closing speed (positive while approaching).
template <class Gap, class Speed>
ImpactResult measure_impact(Solver& solver, Gap gap, Speed approach_speed) {
  const double v_in = approach_speed();
  const double dt = solver.scene().time_step;
  double previous = gap(), t_start = -1.0, t_end = -1.0;
  for (int k = 0; k < 100000 && t_end < 0.0; ++k) {
    solver.step();
    const double g = gap();
    const double t = solver.world().time;
    if (previous > 0.0 && g <= 0.0) t_start = t - dt * g / (g - previous);
    if (previous <= 0.0 && g > 0.0 && t_start >= 0.0) t_end = t - dt * g / (g - previous);
    previous = g;
  }
  return {-approach_speed() / v_in, t_end - t_start};
}

}  // namespace polydem::test
