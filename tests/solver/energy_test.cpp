// An elastic, frictionless box of 200 spheres conserves total energy (kinetic + spring) to 0.5 % over
// 1e5 steps: a check on the integrator and on the contact bookkeeping (a missed or doubled contact
// shows up as an energy jump).
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "polydem/random.hpp"
#include "test_scenes.hpp"

namespace polydem {
namespace {

double spring_energy(const Solver& solver) {
  const World& w = solver.world();
  const double k_pp = solver.scene().particle_particle.normal_stiffness;
  const double k_pw = solver.scene().particle_wall.normal_stiffness;
  double e = 0.0;
  for (std::size_t i = 0; i < w.body_count(); ++i) {
    for (std::size_t j = i + 1; j < w.body_count(); ++j) {
      const double overlap = w.radius[i] + w.radius[j] - (w.position[i] - w.position[j]).norm();
      if (overlap > 0) e += 0.5 * k_pp * overlap * overlap;
    }
    // Box walls are the planes |x| = L: penetration beyond L - r.
    for (int axis = 0; axis < 3; ++axis) {
      const double overlap = std::abs(w.position[i][axis]) + w.radius[i] - 0.1;
      if (overlap > 0) e += 0.5 * k_pw * overlap * overlap;
    }
  }
  return e;
}

TEST(Energy, ElasticFrictionlessBoxConservesEnergy) {
  Scene s = test::sphere_scene();
  s.gravity = Vec3::Zero();
  s.particle_particle.restitution = 1.0;
  s.particle_particle.friction = 0.0;
  s.particle_wall = s.particle_particle;
  const double half = 0.1;
  for (int axis = 0; axis < 3; ++axis) {
    for (double side : {-1.0, 1.0}) {
      Vec3 c = Vec3::Zero(), n = Vec3::Zero();
      c[axis] = side * half;
      n[axis] = -side;
      s.walls.push_back(test::plane_wall(c, n, half));
    }
  }
  SplitMix64 rng(7);
  const double spacing = 0.2 / 6.0;  // 6 x 6 x 6 lattice sites in the box, 200 used
  for (int k = 0; k < 200; ++k) {
    const Vec3 site(-half + spacing * (0.5 + k % 6), -half + spacing * (0.5 + (k / 6) % 6),
                    -half + spacing * (0.5 + k / 36));
    const Vec3 v = three_draws<Vec3>([&] { return rng.uniform(-1, 1); });
    test::add_sphere(s, site, v);
  }
  s.time_step = 1e-5;
  Solver solver(s, 2);
  const double e0 = solver.kinetic_energy() + spring_energy(solver);
  double worst = 0.0;
  for (int k = 1; k <= 100000; ++k) {
    solver.step();
    if (k % 5000 == 0) {
      const double e = solver.kinetic_energy() + spring_energy(solver);
      worst = std::max(worst, std::abs(e - e0) / e0);
    }
  }
  EXPECT_LT(worst, 0.005);
  std::cout << "worst relative energy error " << worst << " over 1e5 steps, "
            << solver.profile().neighbour_rebuilds << " rebuilds\n";
  // The box must have been busy for the test to mean anything.
  EXPECT_GT(solver.profile().neighbour_rebuilds, 100);
}

}  // namespace
}  // namespace polydem
