// Stress tests (issue 10): stiff contacts and far-from-origin coordinates, the quick versions of
// bench-stress-stiff-far. (1) A small sphere bed and a small cube bed at k_n = 1e6 and 1e7 N/m with
// `time.dt = auto` drop onto the floor without being refused and without an explosion. (2) The same wall
// impacts at the origin and with the whole scene moved by 1 km: an ulp there is 1.1e-13 m, so the
// rebound may differ from the unmoved one only by rounding, which over the ~100 steps of contact stays
// far below 1e-9 m in position and 1e-6 in the energy ratio (measured: see the bench).
#include <gtest/gtest.h>

#include "../../bench/stress/impacts.hpp"

namespace polydem {
namespace {

class StressStiff : public ::testing::TestWithParam<const char*> {};

TEST_P(StressStiff, StiffBedsAtTheAutoStepDropWithoutBlowingUp) {
  for (const char* k : {"1e6", "1e7"}) {
    const stress::LoadedShape l = stress::load_shape(
        GetParam(), {std::string("particles.stiffness=") + k, std::string("walls.stiffness=") + k});
    Solver solver(stress::bed_scene(l, 2, 2, 3), 1);
    const double mgr = stress::total_mass(solver.world()) * 9.81 * l.shape.bounding_radius;
    // The lowest layer lands after 16 ms; by 40 ms every body has hit something.
    const stress::RunOutcome o = stress::run_for(solver, 0.04);
    SCOPED_TRACE(std::string("k_n = ") + k);
    EXPECT_FALSE(o.refused) << o.message;
    EXPECT_TRUE(o.finite);
    EXPECT_LT(o.peak_energy, mgr);
  }
}

TEST_P(StressStiff, WallImpactMovedByOneKilometreMatchesTheOrigin) {
  const stress::LoadedShape l = stress::load_shape(GetParam());
  const Vec3 km(1000.0, 1000.0, 1000.0);
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const stress::ImpactResult near = stress::wall_impact(l, 3.0, seed);
    const stress::ImpactResult far = stress::wall_impact(l, 3.0, seed, km);
    ASSERT_FALSE(near.refused || far.refused) << near.message << far.message;
    EXPECT_EQ(near.steps, far.steps);
    EXPECT_LT((far.final_position - near.final_position).norm(), 1e-9);
    EXPECT_LT(std::abs(far.energy_ratio - near.energy_ratio), 1e-6);
    std::printf("%s seed %d: |dx| %.3g m, d(E1/E0) %.3g\n", GetParam(), static_cast<int>(seed),
                (far.final_position - near.final_position).norm(),
                std::abs(far.energy_ratio - near.energy_ratio));
  }
}

INSTANTIATE_TEST_SUITE_P(Families, StressStiff, ::testing::Values("sphere", "ps3"));

}  // namespace
}  // namespace polydem
