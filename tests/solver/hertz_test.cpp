// Normal impacts under the Hertz-Mindlin law (hertz_mindlin.hpp), pairs and walls alike, against the
// closed form and against the law's own equation of motion:
//   - undamped (e = 1), the Hertz contact lasts 2.9432 delta_max / v with
//     delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5) (Johnson, Contact Mechanics, 1985, 11.1), and the
//     rebound speed equals the impact speed;
//   - damped (Tsuji-style, gamma ~ delta^(1/4) as LIGGGHTS' `model hertz`), the restitution does not
//     depend on the impact speed, equals e, and the restitution and duration are those of the scalar equation
//     m* delta'' = -(k_n(delta) delta + gamma_n(delta) delta') integrated with RK4 at a step a hundred times
//     finer than the solver's;
//   - a sphere launched sliding on a floor ends rolling at 5/7 of its speed, whatever the law (the
//     tangential spring, cap and damping take part).
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "impact_measure.hpp"
#include "polydem/hertz_mindlin.hpp"
#include "test_scenes.hpp"

namespace polydem {
namespace {

constexpr double kYoungs = 1e7;  // Pa: soft, so a 25 mm sphere's contact lasts ~2 ms at 1 m/s
constexpr double kPoisson = 0.3;

Scene hertz_scene(double restitution) {
  Scene s = test::sphere_scene();
  s.gravity = Vec3::Zero();
  for (ContactModel* m : {&s.particle_particle, &s.particle_wall}) {
    m->law = ContactLaw::kHertzMindlin;
    m->youngs_modulus = kYoungs;
    m->poisson_ratio = kPoisson;
    m->restitution = restitution;
    m->friction = 0.0;
  }
  return s;
}

double effective_modulus() {
  return kYoungs / (2.0 * (1.0 - kPoisson * kPoisson));
}

double hertz_duration(double reduced_mass, double radius, double speed) {
  const double delta_max =
      std::pow(15.0 * reduced_mass * speed * speed / (16.0 * effective_modulus() * std::sqrt(radius)), 0.4);
  return 2.9432 * delta_max / speed;
}

using test::ImpactResult;

// The law's normal equation of motion for one impact at `speed`, RK4 with `steps_per_contact` steps of
// the undamped duration; the end is interpolated where the overlap returns to zero.
ImpactResult reference_impact(double restitution, double reduced_mass, double radius, double speed) {
  const double e_star = effective_modulus();
  const double log_e = std::log(restitution);
  const double beta = log_e / std::sqrt(log_e * log_e + kPi * kPi);
  const double damping = -2.0 * std::sqrt(5.0 / 6.0) * beta * std::sqrt(reduced_mass);
  auto accel = [&](double d, double v) {
    const double root = std::sqrt(radius * std::max(d, 0.0));
    const double f = 4.0 / 3.0 * e_star * root * d + damping * std::sqrt(2.0 * e_star * root) * v;
    return -f / reduced_mass;
  };
  const double h = hertz_duration(reduced_mass, radius, speed) / 20000.0;
  double d = 0.0, v = speed, t = 0.0;
  for (int k = 0; k < 1000000; ++k) {
    const double k1d = v, k1v = accel(d, v);
    const double k2d = v + 0.5 * h * k1v, k2v = accel(d + 0.5 * h * k1d, v + 0.5 * h * k1v);
    const double k3d = v + 0.5 * h * k2v, k3v = accel(d + 0.5 * h * k2d, v + 0.5 * h * k2v);
    const double k4d = v + h * k3v, k4v = accel(d + h * k3d, v + h * k3v);
    const double d_next = d + h / 6.0 * (k1d + 2 * k2d + 2 * k3d + k4d);
    const double v_next = v + h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (k > 0 && d_next <= 0.0) {
      const double frac = d / (d - d_next);
      return {-(v + frac * (v_next - v)) / speed, t + frac * h};
    }
    d = d_next, v = v_next, t += h;
  }
  ADD_FAILURE() << "reference impact did not end";
  return {0.0, 0.0};
}

// Two equal spheres meeting head-on at `speed` (relative), 200 steps per undamped contact.
ImpactResult pair_impact(double restitution, double speed) {
  Scene s = hertz_scene(restitution);
  const double r = s.templates[0].radius;
  s.time_step = hertz_duration(s.templates[0].mass / 2.0, r / 2.0, speed) / 200.0;
  test::add_sphere(s, Vec3(-r - 1e-5, 0, 0), Vec3(speed / 2.0, 0, 0));
  test::add_sphere(s, Vec3(r + 1e-5, 0, 0), Vec3(-speed / 2.0, 0, 0));
  Solver solver(s, 1);
  const World& w = solver.world();
  return test::measure_impact(
      solver, [&] { return (w.position[1] - w.position[0]).norm() - 2.0 * r; },
      [&] { return w.velocity[0].x() - w.velocity[1].x(); });
}

// A sphere hitting a flat wall face at `speed`.
ImpactResult wall_impact(double restitution, double speed) {
  Scene s = hertz_scene(restitution);
  const double r = s.templates[0].radius;
  s.time_step = hertz_duration(s.templates[0].mass, r, speed) / 200.0;
  s.walls.push_back(test::plane_wall(Vec3::Zero(), Vec3::UnitZ(), 0.1));
  // Off the shared diagonal and off the centre, so this is a plain face contact.
  test::add_sphere(s, Vec3(0.03, -0.01, r + 1e-5), Vec3(0, 0, -speed));
  Solver solver(s, 1);
  const World& w = solver.world();
  return test::measure_impact(
      solver, [&] { return w.position[0].z() - r; }, [&] { return w.velocity[0].z(); });
}

TEST(HertzImpact, UndampedDurationIsHertzs) {
  const Scene s = hertz_scene(1.0);
  const double m = s.templates[0].mass, r = s.templates[0].radius;
  for (double v : {0.5, 2.0}) {
    const ImpactResult pair = pair_impact(1.0, v);
    const double tc_pair = hertz_duration(m / 2.0, r / 2.0, v);
    EXPECT_NEAR(pair.restitution, 1.0, 1e-3) << "pair, v = " << v;
    EXPECT_NEAR(pair.duration, tc_pair, 0.01 * tc_pair) << "pair, v = " << v;
    const ImpactResult wall = wall_impact(1.0, v);
    const double tc_wall = hertz_duration(m, r, v);
    EXPECT_NEAR(wall.restitution, 1.0, 1e-3) << "wall, v = " << v;
    EXPECT_NEAR(wall.duration, tc_wall, 0.01 * tc_wall) << "wall, v = " << v;
    std::cout << "undamped v = " << v << ": pair t_c " << pair.duration << " s vs " << tc_pair
              << " s, wall t_c " << wall.duration << " s vs " << tc_wall << " s\n";
  }
}

TEST(HertzImpact, DampedRestitutionIsSpeedIndependentAndFollowsTheLaw) {
  const Scene s = hertz_scene(0.5);
  const double m = s.templates[0].mass, r = s.templates[0].radius;
  for (double e : {0.5, 0.7, 0.9}) {
    const ImpactResult ref_pair = reference_impact(e, m / 2.0, r / 2.0, 1.0);
    const ImpactResult ref_wall = reference_impact(e, m, r, 1.0);
    // The law's restitution is a function of e alone (the same for pairs and walls), and with LIGGGHTS'
    // factor 2 sqrt(5/6) it is e itself (to 1e-6 for e = 0.1-0.9 with this integration).
    EXPECT_NEAR(ref_pair.restitution, ref_wall.restitution, 1e-6) << "e = " << e;
    EXPECT_NEAR(ref_wall.restitution, e, 1e-4) << "e = " << e;
    for (double v : {0.5, 2.0}) {
      const ImpactResult pair = pair_impact(e, v), wall = wall_impact(e, v);
      EXPECT_NEAR(pair.restitution, ref_pair.restitution, 0.005 * ref_pair.restitution)
          << "pair, e = " << e << ", v = " << v;
      EXPECT_NEAR(wall.restitution, ref_wall.restitution, 0.005 * ref_wall.restitution)
          << "wall, e = " << e << ", v = " << v;
      // The duration scales as v^(-1/5) like the undamped one.
      const double scale = std::pow(v, -0.2);
      EXPECT_NEAR(pair.duration, ref_pair.duration * scale, 0.01 * ref_pair.duration * scale)
          << "pair, e = " << e << ", v = " << v;
      EXPECT_NEAR(wall.duration, ref_wall.duration * scale, 0.01 * ref_wall.duration * scale)
          << "wall, e = " << e << ", v = " << v;
      std::cout << "e = " << e << ", v = " << v << ": restitution pair " << pair.restitution << ", wall "
                << wall.restitution << ", equation of motion " << ref_wall.restitution << "\n";
    }
  }
}

// Launched sliding without spin on a floor, a sphere slows by friction until it rolls, then at 5/7 of its
// launch speed (the angular impulse about the contact point is conserved).
TEST(HertzImpact, SlidingSphereEndsRollingAtFiveSevenths) {
  Scene s = hertz_scene(0.5);
  s.gravity = Vec3(0, 0, -9.81);
  s.particle_wall.friction = 0.3;
  const double r = s.templates[0].radius, m = s.templates[0].mass;
  s.time_step = hertz_duration(m, r, 0.1) / 100.0;
  s.walls.push_back(test::plane_wall(Vec3::Zero(), Vec3::UnitZ(), 1.0));
  // Resting on the floor at its static Hertz overlap, so it does not bounce.
  const double static_overlap =
      std::pow(m * 9.81 / (4.0 / 3.0 * effective_modulus() * std::sqrt(r)), 2.0 / 3.0);
  const double v0 = 1.0;
  test::add_sphere(s, Vec3(-0.3, 0.01, r - static_overlap), Vec3(v0, 0, 0));
  Solver solver(s, 1);
  const World& w = solver.world();
  // Sliding ends after 2 v0 / (7 mu g) = 0.097 s; run twice as long.
  const auto steps = static_cast<int>(0.2 / s.time_step);
  for (int k = 0; k < steps; ++k) solver.step();
  EXPECT_NEAR(w.velocity[0].x(), 5.0 / 7.0 * v0, 0.01 * v0);
  EXPECT_NEAR(w.angular_velocity[0].y() * r, w.velocity[0].x(), 0.01 * v0) << "not rolling";
  std::cout << "sliding sphere: v = " << w.velocity[0].x() << " m/s (5/7 v0 = " << 5.0 / 7.0 * v0
            << "), omega r = " << w.angular_velocity[0].y() * r << " m/s\n";
}

}  // namespace
}  // namespace polydem
