// Stress test (issue 10): one shape per family (sphere, cluster CLS2, cube PS3) thrown at a wall and at
// itself at 1, 3 and 10 m/s in seeded random orientations, with the study's contact law (e = 0.7,
// mu = 0.3): no NaN, no tunnelling, the impact is over within 0.2 s, and no energy gain. A run may be
// refused by the overlap guard only where the physics makes it deep: when the free-flight estimate of
// the overlap, v sqrt(m / k_n), exceeds the guard's 25 % of the smallest contact radius (a cluster's
// sub-sphere at 10 m/s). bench-stress-impact prints the full table, with the elastic gains.
#include <gtest/gtest.h>

#include <cmath>

#include "../../bench/stress/impacts.hpp"

namespace polydem {
namespace {

double smallest_contact_radius(const ShapeTemplate& t) {
  if (t.kind == ShapeKind::kCluster) return *std::min_element(t.sphere_radii.begin(), t.sphere_radii.end());
  return t.kind == ShapeKind::kSphere ? t.radius : t.bounding_radius;
}

class StressImpact : public ::testing::TestWithParam<const char*> {};

TEST_P(StressImpact, NoNanNoTunnellingNoGainAtOneThreeAndTenMetresPerSecond) {
  const stress::LoadedShape l = stress::load_shape(GetParam());
  const double r_min = smallest_contact_radius(l.shape);
  for (bool on_wall : {true, false}) {
    for (double v : {1.0, 3.0, 10.0}) {
      const double reduced = on_wall ? l.shape.mass : 0.5 * l.shape.mass;
      const double k = (on_wall ? l.particle_wall : l.particle_particle).normal_stiffness;
      const bool deep = v * std::sqrt(reduced / k) > kMaxOverlapFraction * r_min;
      for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        const stress::ImpactResult r =
            on_wall ? stress::wall_impact(l, v, seed) : stress::pair_impact(l, v, seed);
        SCOPED_TRACE(std::string(on_wall ? "wall" : "pair") + " impact at " + std::to_string(v) +
                     " m/s, seed " + std::to_string(seed));
        EXPECT_TRUE(r.finite);
        EXPECT_FALSE(r.tunnelled);
        if (r.refused) {
          EXPECT_TRUE(deep) << r.message;
          EXPECT_NE(r.message.find("overlaps"), std::string::npos) << r.message;
          continue;
        }
        EXPECT_FALSE(r.unfinished);
        EXPECT_LE(r.energy_ratio, 1.0) << "kinetic energy after / before";
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Families, StressImpact, ::testing::Values("sphere", "cls2", "ps3"));

}  // namespace
}  // namespace polydem
