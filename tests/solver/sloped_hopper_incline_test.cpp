// A sphere released on a sloped wall of the shipped 30- and 60-degree hoppers (designs 3 and 5) rolls
// without slipping with a = 5/7 g sin(alpha) when tan(alpha) < 3.5 mu, and slides with
// a = g (sin(alpha) - mu cos(alpha)) otherwise: the wall mesh of the pyramid has the slope it should,
// its facets give one contact, and the Cundall-Strack spring with its Coulomb cap acts along the slope.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "test_scenes.hpp"

namespace polydem {
namespace {

struct Motion {
  double acceleration = 0.0;  // m/s^2 along the slope, least-squares slope of v(t)
  double max_slip = 0.0;      // m/s, speed of the contact point after the start-up transient
  int samples = 0;
};

// design: 3 (30 degrees) or 5 (60 degrees); the sphere starts on the x+ slope at y = 0, away from the
// seams with the y slopes, and is followed until it is two radii from the orifice edge.
Motion release_on_hopper_slope(int design, double mu) {
  Scene scene =
      load_scene(std::string(POLYDEM_SOURCE_DIR) + "/hoppers/design" + std::to_string(design) + ".cfg",
                 {"fill.mass=0.01", "walls.friction=" + std::to_string(mu)});
  const double alpha = (design == 3 ? 30.0 : 60.0) * kPi / 180.0;
  const double s = std::sin(alpha), c = std::cos(alpha);
  const double a = 0.075;         // m, half the 6d orifice
  const Vec3 inward(-s, 0.0, c);  // normal of the x+ slope, into the hopper
  const Vec3 downhill(-c, 0.0, -s);
  const ShapeTemplate& sphere = scene.templates.at(0);
  const double r = sphere.radius;
  const double rest = sphere.mass * 9.81 * c / scene.particle_wall.normal_stiffness;
  const Vec3 on_slope(0.18, 0.0, (0.18 - a) * std::tan(alpha));  // a point of the slope surface
  scene.bodies.assign(1, BodyInit{});
  scene.bodies[0].position = on_slope + (r - rest) * inward;
  scene.insertions.clear();

  Solver solver(scene, 1);
  const World& w = solver.world();
  Motion m;
  double st = 0, sv = 0, stt = 0, stv = 0;
  while (w.position[0].x() > a + 2.0 * r) {
    solver.step();
    const double t = w.time;
    if (t < 0.02) continue;  // the start-up transient of the tangential spring
    const double v = w.velocity[0].dot(downhill);
    st += t, sv += v, stt += t * t, stv += t * v, ++m.samples;
    const Vec3 contact_velocity = w.velocity[0] + w.angular_velocity[0].cross(-r * inward);
    m.max_slip = std::max(m.max_slip, contact_velocity.norm());
    EXPECT_NEAR(w.position[0].y(), 0.0, 1e-6) << "no sideways drift on a plane slope";
  }
  m.acceleration = (m.samples * stv - st * sv) / (m.samples * stt - st * st);
  return m;
}

void expect_rolling(int design, double mu) {
  const double alpha = (design == 3 ? 30.0 : 60.0) * kPi / 180.0;
  ASSERT_LT(std::tan(alpha), 3.5 * mu);
  const Motion m = release_on_hopper_slope(design, mu);
  ASSERT_GT(m.samples, 1000);
  const double expected = 5.0 / 7.0 * 9.81 * std::sin(alpha);
  EXPECT_NEAR(m.acceleration, expected, 0.01 * expected);
  EXPECT_LT(m.max_slip, 0.01);  // m/s, at up to ~1 m/s: the contact point stays put
  std::cout << "design " << design << ", mu = " << mu << ": rolls with a = " << m.acceleration << " m/s^2 vs "
            << expected << ", max slip " << m.max_slip << " m/s over " << m.samples << " steps\n";
}

void expect_sliding(int design, double mu) {
  const double alpha = (design == 3 ? 30.0 : 60.0) * kPi / 180.0;
  ASSERT_GT(std::tan(alpha), 3.5 * mu);
  const Motion m = release_on_hopper_slope(design, mu);
  ASSERT_GT(m.samples, 1000);
  const double expected = 9.81 * (std::sin(alpha) - mu * std::cos(alpha));
  EXPECT_NEAR(m.acceleration, expected, 0.01 * expected);
  EXPECT_GT(m.max_slip, 0.1) << "a sliding contact point moves";
  std::cout << "design " << design << ", mu = " << mu << ": slides with a = " << m.acceleration
            << " m/s^2 vs " << expected << "\n";
}

TEST(SlopedHopperIncline, RollsOnTheThirtyDegreeWall) {
  expect_rolling(3, 0.6);
}
TEST(SlopedHopperIncline, SlidesOnTheThirtyDegreeWall) {
  expect_sliding(3, 0.1);
}
TEST(SlopedHopperIncline, RollsOnTheSixtyDegreeWall) {
  expect_rolling(5, 0.9);
}
TEST(SlopedHopperIncline, SlidesOnTheSixtyDegreeWall) {
  expect_sliding(5, 0.3);
}

}  // namespace
}  // namespace polydem
