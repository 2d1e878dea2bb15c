// A sphere resting on the floor: the overlap settles at m g / k_n and stays there.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "test_scenes.hpp"

namespace polydem {
namespace {

// The sphere sits on the diagonal shared by the floor's two triangles: the floor must push once, not
// twice, or the overlap would be half the expected value.
TEST(Resting, EquilibriumOverlapAndNoDrift) {
  Scene s = test::sphere_scene();
  s.walls.push_back(test::plane_wall(Vec3::Zero(), Vec3::UnitZ(), 0.1));
  const double r = s.templates[0].radius;
  test::add_sphere(s, Vec3(0, 0, r + 2e-3));
  Solver solver(s, 1);
  const World& w = solver.world();
  for (int k = 0; k < 30000; ++k) solver.step();  // 0.3 s: drop and settle
  const double expected = s.templates[0].mass * 9.81 / s.particle_wall.normal_stiffness;
  const double overlap = r - w.position[0].z();
  EXPECT_NEAR(overlap, expected, 0.01 * expected);
  std::cout << "resting overlap " << overlap << " m vs m g / k_n = " << expected << " m\n";

  const Vec3 settled = w.position[0];
  double max_speed = 0.0, max_spin = 0.0;
  for (int k = 0; k < 100000; ++k) {
    solver.step();
    max_speed = std::max(max_speed, w.velocity[0].norm());
    max_spin = std::max(max_spin, w.angular_velocity[0].norm());
  }
  EXPECT_LT((w.position[0] - settled).norm(), 1e-9);
  EXPECT_LT(max_speed, 1e-6);
  EXPECT_LT(max_spin, 1e-6);
  EXPECT_NEAR(r - w.position[0].z(), expected, 0.01 * expected);
}

// Summing a shared-edge touch from both triangles would double the floor force on a sphere resting
// exactly over the diagonal; check the force balance directly.
TEST(Resting, SharedEdgeCountsOnce) {
  Scene s = test::sphere_scene();
  s.walls.push_back(test::plane_wall(Vec3::Zero(), Vec3::UnitZ(), 0.1));
  const double r = s.templates[0].radius;
  const double overlap = 1e-4;
  test::add_sphere(s, Vec3(0, 0, r - overlap));
  Solver solver(s, 1);
  EXPECT_NEAR(solver.world().contact_force[0].z(), s.particle_wall.normal_stiffness * overlap, 1e-9);
}

}  // namespace
}  // namespace polydem
