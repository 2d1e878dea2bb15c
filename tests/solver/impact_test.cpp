// Normal impacts against the closed form of the linear spring-dashpot (the damped linear oscillator):
// the rebound speed ratio equals the configured restitution and the contact lasts pi / omega.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "impact_measure.hpp"
#include "test_scenes.hpp"

namespace polydem {
namespace {

using test::ImpactResult;

TEST(Impact, SphereSphereRestitutionAndDuration) {
  for (double e : {0.5, 0.7, 0.9}) {
    Scene s = test::sphere_scene();
    s.gravity = Vec3::Zero();
    s.particle_particle.restitution = e;
    s.particle_particle.friction = 0.0;
    const double r = s.templates[0].radius;
    const double m_eff = s.templates[0].mass / 2.0;
    const double tc = contact_duration(s.particle_particle, m_eff);
    s.time_step = tc / 100.0;
    test::add_sphere(s, Vec3(-r - 1e-4, 0, 0), Vec3(0.5, 0, 0));
    test::add_sphere(s, Vec3(r + 1e-4, 0, 0), Vec3(-0.5, 0, 0));
    Solver solver(s, 1);
    const World& w = solver.world();
    const ImpactResult res = test::measure_impact(
        solver, [&] { return (w.position[1] - w.position[0]).norm() - 2.0 * r; },
        [&] { return w.velocity[0].x() - w.velocity[1].x(); });
    EXPECT_NEAR(res.restitution, e, 0.01 * e) << "e = " << e;
    EXPECT_NEAR(res.duration, tc, 0.02 * tc) << "e = " << e;
    std::cout << "sphere-sphere e = " << e << ": measured " << res.restitution << ", t_c " << res.duration
              << " s vs " << tc << " s\n";
  }
}

TEST(Impact, SphereWallRestitutionAndDuration) {
  for (double e : {0.5, 0.7, 0.9}) {
    Scene s = test::sphere_scene();
    s.gravity = Vec3::Zero();
    s.particle_wall.restitution = e;
    s.particle_wall.friction = 0.0;
    s.walls.push_back(test::plane_wall(Vec3::Zero(), Vec3::UnitZ(), 0.1));
    const double r = s.templates[0].radius;
    const double tc = contact_duration(s.particle_wall, s.templates[0].mass);
    s.time_step = tc / 100.0;
    // Off the shared diagonal and off the centre, so this is a plain face contact.
    test::add_sphere(s, Vec3(0.03, -0.01, r + 1e-4), Vec3(0, 0, -1.0));
    Solver solver(s, 1);
    const World& w = solver.world();
    const ImpactResult res = test::measure_impact(
        solver, [&] { return w.position[0].z() - r; }, [&] { return w.velocity[0].z(); });
    EXPECT_NEAR(res.restitution, e, 0.01 * e) << "e = " << e;
    EXPECT_NEAR(res.duration, tc, 0.02 * tc) << "e = " << e;
    std::cout << "sphere-wall e = " << e << ": measured " << res.restitution << ", t_c " << res.duration
              << " s vs " << tc << " s\n";
  }
}

// At the production time step (62 steps per contact) the restitution is still within 1 %.
TEST(Impact, RestitutionAtDefaultTimeStep) {
  Scene s = test::sphere_scene();
  s.gravity = Vec3::Zero();
  s.particle_wall.friction = 0.0;
  s.time_step = 1e-5;
  s.walls.push_back(test::plane_wall(Vec3::Zero(), Vec3::UnitZ(), 0.1));
  const double r = s.templates[0].radius;
  test::add_sphere(s, Vec3(0.03, -0.01, r + 1e-4), Vec3(0, 0, -2.0));
  Solver solver(s, 1);
  const World& w = solver.world();
  const ImpactResult res = test::measure_impact(
      solver, [&] { return w.position[0].z() - r; }, [&] { return w.velocity[0].z(); });
  EXPECT_NEAR(res.restitution, 0.7, 0.007);
  std::cout << "sphere-wall at dt = 1e-5 s: measured e = " << res.restitution << "\n";
}

}  // namespace
}  // namespace polydem
