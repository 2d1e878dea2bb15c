// High-speed impacts for the stress tests (issue 10): a body thrown at a wall, and two bodies thrown at
// each other, with no gravity, so that the kinetic energy before and after is the whole energy budget.
// What must hold: no tunnelling (the body comes back on its own side of the wall, the two bodies on
// their own sides of each other), a finite state, and no energy gain, except the gain the multi-point
// mean is known to give (solver/DESIGN.md, "The mean is not conservative"), which is measured here.
#pragma once

#include <algorithm>
#include <random>
#include <string>

#include "polydem/body_pose.hpp"
#include "stress_scenes.hpp"

namespace polydem::stress {

// The lowest point of body i's surface along z (m): its lowest vertex, lowest sub-sphere or sphere.
inline double lowest_point(const World& w, const Scene& s, std::size_t i) {
  const ShapeTemplate& t = s.templates.at(w.template_index[i]);
  if (t.kind == ShapeKind::kPolyhedron) {
    double low = std::numeric_limits<double>::infinity();
    std::vector<Vec3> scratch;
    for (const Vec3& x : current_vertices(w, t, i, scratch)) low = std::min(low, x.z());
    return low;
  }
  if (t.kind == ShapeKind::kCluster) {
    double low = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < t.sphere_radii.size(); ++k)
      low = std::min(low, w.element_position[w.element_begin[i] + k].z() - t.sphere_radii[k]);
    return low;
  }
  return w.position[i].z() - t.radius;
}

struct ImpactResult {
  bool refused = false;  // SimulationError
  std::string message;
  bool finite = true;
  bool tunnelled = false;   // ended on the wrong side of the wall or of the other body
  bool unfinished = false;  // still in contact (or not yet clear) after the time allowed
  double energy_ratio = 0;  // kinetic energy after / before
  double deepest = 0;       // m: wall impacts, deepest the surface went below the wall plane (>= 0)
  Vec3 final_position = Vec3::Zero();  // m, wall impacts, relative to the (moved) origin
  std::int64_t steps = 0;
};

// Steps until `done` holds (the bodies have separated), at most `max_time` seconds.
template <class Done>
inline bool run_until(Solver& solver, double max_time, ImpactResult& r, Done done, double* deepest = nullptr,
                      double floor_z = 0.0) {
  const auto steps = static_cast<std::int64_t>(max_time / solver.scene().time_step);
  try {
    for (std::int64_t k = 0; k < steps; ++k) {
      solver.step();
      if (deepest) *deepest = std::max(*deepest, floor_z - lowest_point(solver.world(), solver.scene(), 0));
      if (done(solver.world())) return true;
    }
  } catch (const SimulationError& e) {
    r.refused = true;
    r.message = e.what();
  }
  return false;
}

// A body at `speed` (m/s) onto the floor z = 0, randomly oriented, about 1 mm above it, no gravity. Over when
// the body is moving away from the floor with all of its surface 1 mm above it. `shift` moves the whole
// scene (far-from-origin coordinates).
inline ImpactResult wall_impact(const LoadedShape& l, double speed, std::uint64_t seed,
                                const Vec3& shift = Vec3::Zero()) {
  Scene s = empty_scene(l, "stress wall impact");
  s.gravity = Vec3::Zero();
  s.walls.push_back(test::plane_wall(Vec3::Zero(), Vec3::UnitZ(), 0.5, "floor"));
  std::mt19937_64 rng(seed);
  const Quat q = random_rotation(rng);
  add_body(s, Vec3(0.0, 0.0, 1.0), q);
  {
    // Place the lowest point 1 mm above the floor: pose the body once, clear of the floor.
    Solver probe(s, 1);
    // Half a step's travel more than 1 mm, so that first touch never falls on a step (where the
    // overlap is zero up to rounding and the dashpot force c_n v jumps in or not by chance).
    s.bodies[0].position.z() = 1e-3 + 0.5 * speed * s.time_step + 1.0 - lowest_point(probe.world(), s, 0);
  }
  s.bodies[0].velocity = Vec3(0.0, 0.0, -speed);
  s = shifted(s, shift);
  Solver solver(s, 1);
  const double e0 = solver.kinetic_energy();
  ImpactResult r;
  const bool over = run_until(
      solver, 0.2, r,
      [&](const World& w) { return w.velocity[0].z() > 0.0 && lowest_point(w, s, 0) - shift.z() > 1e-3; },
      &r.deepest, shift.z());
  r.finite = state_finite(solver.world());
  r.tunnelled = !r.refused && solver.world().position[0].z() - shift.z() < 0.0;
  r.final_position = solver.world().position[0] - shift;
  r.steps = solver.world().step;
  r.unfinished = !r.refused && !over;
  r.energy_ratio = solver.kinetic_energy() / e0;
  return r;
}

// Two bodies at relative `speed` (m/s) along x, randomly oriented, their bounding spheres 1 mm apart,
// with a random offset of up to a quarter of the bounding radius in y and in z (less than the
// inscribed radius of every shape here, so the bodies cannot miss each other), no gravity. Over when their
// bounding spheres are apart again and receding.
inline ImpactResult pair_impact(const LoadedShape& l, double speed, std::uint64_t seed) {
  Scene s = empty_scene(l, "stress pair impact");
  s.gravity = Vec3::Zero();
  std::mt19937_64 rng(seed);
  const double r = l.shape.bounding_radius;
  std::uniform_real_distribution<double> u(-0.25 * r, 0.25 * r);
  const Quat qa = random_rotation(rng), qb = random_rotation(rng);
  const Vec3 offset(0.0, u(rng), u(rng));
  add_body(s, Vec3(-r - 0.5e-3, 0, 0), qa, Vec3(0.5 * speed, 0, 0));
  add_body(s, Vec3(r + 0.5e-3, 0, 0) + offset, qb, Vec3(-0.5 * speed, 0, 0));
  Solver solver(s, 1);
  const double e0 = solver.kinetic_energy();
  ImpactResult res;
  const bool over = run_until(solver, 0.2, res, [&](const World& w) {
    const Vec3 d = w.position[1] - w.position[0];
    return d.norm() > 2.0 * r + 1e-3 && d.dot(w.velocity[1] - w.velocity[0]) > 0.0;
  });
  res.finite = state_finite(solver.world());
  const World& w = solver.world();
  res.tunnelled = !res.refused && w.position[1].x() - w.position[0].x() < 0.0;
  res.unfinished = !res.refused && !over;
  res.energy_ratio = solver.kinetic_energy() / e0;
  return res;
}

}  // namespace polydem::stress
