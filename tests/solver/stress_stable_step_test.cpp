// Stress test (issue 10): the solver's own judgement of a time step against the step at which a settled
// bed really blows up, for one shape per family (sphere, cluster CLS2, cube PS3). The start-up check
// (check_time_step: at least kMinStepsPerContact steps per shortest contact) must refuse every step
// that blows up, with margin, `time.dt = auto` must be stable, and a run started past the check
// (time.allow_coarse_step) at twice the largest stable step must be stopped by the running solver
// (SimulationError), not explode silently. bench-stress-stable-step prints the full table.
#include <gtest/gtest.h>

#include "../../bench/stress/stress_scenes.hpp"

namespace polydem {
namespace {

class StressStableStep : public ::testing::TestWithParam<const char*> {};

TEST_P(StressStableStep, CheckRefusesEveryBlowUpAndAutoIsStable) {
  const stress::LoadedShape l = stress::load_shape(GetParam());
  const Scene bed = stress::bed_scene(l, 2, 2, 7);
  const stress::StabilityProbe p = stress::settle_bed(bed, 0.3, 0.05);
  const double limit = shortest_contact(bed).duration / kMinStepsPerContact;

  const stress::Trial at_auto = stress::try_step(p, l.auto_dt);
  EXPECT_FALSE(at_auto.blew_up) << at_auto.outcome.message;
  EXPECT_LT(at_auto.outcome.final_energy, 1e-3 * p.blow_up_energy);

  const auto [stable, unstable] = stress::bisect_stable_step(p, l.auto_dt, 1.1);
  ASSERT_GT(unstable.dt, 0.0) << "no step up to 1024 x auto blew up";
  // Margin: the bed survives at least twice the largest step the check lets through (measured 11-19x).
  EXPECT_GT(stable.dt, 2.0 * limit) << "largest stable " << stable.dt << " s, check's limit " << limit
                                    << " s";
  Scene refused = p.settled;
  refused.time_step = unstable.dt;
  EXPECT_THROW(check_time_step(refused), InputError);

  const stress::Trial twice = stress::try_step(p, 2.0 * stable.dt);
  EXPECT_TRUE(twice.outcome.refused) << "at " << twice.dt << " s: peak kinetic energy "
                                     << twice.outcome.peak_energy << " J, finite " << twice.outcome.finite;
}

INSTANTIATE_TEST_SUITE_P(Families, StressStableStep, ::testing::Values("sphere", "cls2", "ps3"));

}  // namespace
}  // namespace polydem
