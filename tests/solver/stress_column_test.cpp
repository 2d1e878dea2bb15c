// Stress test (issue 10), the short version of bench-stress-column: a column of 2 x 2 x 8 spheres in a
// walled box, dropped from a loose lattice and left for 2 s under gravity at `time.dt = auto`. No
// explosion (finite, never refused, kinetic energy after 1 s below 1 % of M g R) and no creep: the mean
// height of the top layer moves by less than 1e-6 m from 1 s to 2 s, a tenth of the column's elastic
// compression (about 8 layers x m g / k_n = 6e-6 m). The bench runs every family for 10 s.
#include <gtest/gtest.h>

#include <algorithm>

#include "../../bench/stress/stress_scenes.hpp"

namespace polydem {
namespace {

double top_layer_height(const World& w, int count) {
  std::vector<double> z;
  for (const Vec3& p : w.position) z.push_back(p.z());
  std::sort(z.begin(), z.end(), std::greater<>());
  double sum = 0.0;
  for (int k = 0; k < count; ++k) sum += z[k];
  return sum / count;
}

TEST(StressColumn, SphereColumnNeitherCreepsNorExplodes) {
  const stress::LoadedShape l = stress::load_shape("sphere");
  Solver solver(stress::bed_scene(l, 2, 8, 11, Vec3::Zero(), 1.2), 1);
  const double mgr = stress::total_mass(solver.world()) * 9.81 * l.shape.bounding_radius;
  const stress::RunOutcome drop = stress::run_for(solver, 1.0);
  ASSERT_FALSE(drop.refused) << drop.message;
  const double top_settled = top_layer_height(solver.world(), 4);
  const stress::RunOutcome rest = stress::run_for(solver, 1.0);
  ASSERT_FALSE(rest.refused) << rest.message;
  EXPECT_TRUE(rest.finite);
  EXPECT_LT(rest.peak_energy, 1e-2 * mgr);
  EXPECT_LT(std::abs(top_layer_height(solver.world(), 4) - top_settled), 1e-6);
}

}  // namespace
}  // namespace polydem
