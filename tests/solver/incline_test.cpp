// A sphere released on an incline: rolls without slipping with a = 5/7 g sin(theta) when
// tan(theta) < 3.5 mu, slides with a = g (sin(theta) - mu cos(theta)) otherwise.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "test_scenes.hpp"

namespace polydem {
namespace {

struct Motion {
  double acceleration;  // m/s^2 along the slope, least-squares fit of v(t)
  double max_slip;      // m/s, contact-point speed after the start-up transient
};

Motion release_on_incline(double theta_deg, double mu) {
  const double theta = theta_deg * kPi / 180.0;
  Scene s = test::sphere_scene();
  s.particle_wall.friction = mu;
  const Vec3 n(std::sin(theta), 0.0, std::cos(theta));
  const Vec3 downhill(std::cos(theta), 0.0, -std::sin(theta));
  s.walls.push_back(test::plane_wall(Vec3::Zero(), n, 0.5));
  const double r = s.templates[0].radius;
  const double rest = s.templates[0].mass * 9.81 * std::cos(theta) / s.particle_wall.normal_stiffness;
  test::add_sphere(s, -0.3 * downhill + (r - rest) * n + Vec3(0, 0.05, 0));
  Solver solver(s, 1);
  const World& w = solver.world();
  double st = 0, sv = 0, stt = 0, stv = 0, count = 0, max_slip = 0;
  for (int k = 0; k < 30000; ++k) {
    solver.step();
    const double t = w.time;
    if (t < 0.05) continue;
    const double v = w.velocity[0].dot(downhill);
    st += t, sv += v, stt += t * t, stv += t * v, ++count;
    const Vec3 contact_velocity = w.velocity[0] + w.angular_velocity[0].cross(-r * n);
    max_slip = std::max(max_slip, contact_velocity.norm());
  }
  return {(count * stv - st * sv) / (count * stt - st * st), max_slip};
}

TEST(Incline, RollsWithoutSlipping) {
  const double theta = 20.0, mu = 0.3;
  ASSERT_LT(std::tan(theta * kPi / 180.0), 3.5 * mu);
  const Motion m = release_on_incline(theta, mu);
  const double expected = 5.0 / 7.0 * 9.81 * std::sin(theta * kPi / 180.0);
  EXPECT_NEAR(m.acceleration, expected, 0.01 * expected);
  std::cout << "rolling: a = " << m.acceleration << " m/s^2 vs " << expected << ", max slip " << m.max_slip
            << " m/s\n";
  EXPECT_LT(m.max_slip, 0.01);  // m/s, after 0.3 s at ~0.7 m/s: the contact point stays put
}

TEST(Incline, SlidesWithCoulombFriction) {
  const double theta = 30.0, mu = 0.1;
  ASSERT_GT(std::tan(theta * kPi / 180.0), 3.5 * mu);
  const Motion m = release_on_incline(theta, mu);
  const double t = theta * kPi / 180.0;
  const double expected = 9.81 * (std::sin(t) - mu * std::cos(t));
  EXPECT_NEAR(m.acceleration, expected, 0.01 * expected);
  std::cout << "sliding: a = " << m.acceleration << " m/s^2 vs " << expected << "\n";
}

}  // namespace
}  // namespace polydem
