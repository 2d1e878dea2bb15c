// Scenes of the stability stress tests (issue 10), shared by the bench programs in bench/stress and the
// quick tests tests/solver/stress_*_test.cpp. The particles are the study's, loaded through the hopper
// scene files (hoppers/design1.cfg with particles.shape and --set overrides), so a stress scene meets the
// same templates, contact models and `time.dt = auto` step as a hopper run; the geometry (a floor, a box,
// two bodies) is built in code so that every scene is small and its outcome has a plain physical reading.
// Only the public API of the engine is used (Scene, Solver, World), never its internals.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "../../tests/solver/test_scenes.hpp"
#include "polydem/error.hpp"
#include "polydem/scene.hpp"
#include "polydem/scene_loader.hpp"
#include "polydem/solver.hpp"

namespace polydem::stress {

// The study's particles as a hopper run loads them: the template, the contact models and the step that
// `time.dt = auto` chooses for them (which also depends on the wall model, design 1 having walls).
struct LoadedShape {
  std::string name;  // particles.shape
  ShapeTemplate shape;
  ContactModel particle_particle, particle_wall;
  MultiContact multi_contact = MultiContact::kMean;
  PolyhedronContact polyhedron_contact;
  double auto_dt = 0.0;  // s
};

// `overrides` are scene keys (e.g. "particles.stiffness=1e6") applied on top of design 1.
inline LoadedShape load_shape(const std::string& shape, const std::vector<std::string>& overrides = {}) {
  std::vector<std::string> o = {"particles.shape=" + shape, "fill.mass=0.05", "fill.pour=off"};
  o.insert(o.end(), overrides.begin(), overrides.end());
  const Scene s = test::design1(o);
  LoadedShape l;
  l.name = shape;
  l.shape = s.templates.at(0);
  l.particle_particle = s.particle_particle;
  l.particle_wall = s.particle_wall;
  l.multi_contact = s.multi_contact;
  l.polyhedron_contact = s.polyhedron_contact;
  l.auto_dt = s.time_step;
  return l;
}

// The four shape families of the stress tests: sphere, cluster, and a round and a sharp polyhedron.
inline const std::vector<std::string>& families() {
  static const std::vector<std::string> f = {"sphere", "cls2", "ps1", "ps3"};
  return f;
}

// An empty scene with the loaded particles (template 0), gravity on, the probe out of the way, and the
// auto step.
inline Scene empty_scene(const LoadedShape& l, const std::string& label) {
  Scene s;
  s.source = label;
  s.templates = {l.shape};
  s.particle_particle = l.particle_particle;
  s.particle_wall = l.particle_wall;
  s.multi_contact = l.multi_contact;
  s.polyhedron_contact = l.polyhedron_contact;
  s.time_step = l.auto_dt;
  s.probe.floor_z = -1e9;
  s.probe.sink_z = -2e9;
  return s;
}

// A uniformly random rotation (Shoemake's method), from the seeded generator.
inline Quat random_rotation(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double u1 = u(rng), u2 = u(rng), u3 = u(rng);
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  return Quat(a * std::sin(2.0 * kPi * u2), a * std::cos(2.0 * kPi * u2), b * std::sin(2.0 * kPi * u3),
              b * std::cos(2.0 * kPi * u3))
      .normalized();
}

inline void add_body(Scene& s, const Vec3& position, const Quat& orientation,
                     const Vec3& velocity = Vec3::Zero(), const Vec3& angular_velocity = Vec3::Zero()) {
  BodyInit b;
  b.template_index = 0;
  b.position = position;
  b.orientation = orientation;
  b.velocity = velocity;
  b.angular_velocity = angular_velocity;
  s.bodies.push_back(b);
}

// An open box: a floor at z = `floor` and four vertical walls enclosing [x0, x0 + side] x [y0, y0 + side],
// each wall a square plane of half-size `half` (so it reaches `half` above and below its centre).
inline void add_box(Scene& s, const Vec3& corner, double side, double height) {
  const double h = 0.5 * side, half = std::max(h, 0.5 * height) * 1.05;
  const Vec3 c = corner + Vec3(h, h, 0.0);
  s.walls.push_back(test::plane_wall(c, Vec3::UnitZ(), half, "floor"));
  const Vec3 up(0.0, 0.0, 0.5 * height);
  s.walls.push_back(test::plane_wall(c + Vec3(-h, 0, 0) + up, Vec3::UnitX(), half, "x0"));
  s.walls.push_back(test::plane_wall(c + Vec3(h, 0, 0) + up, -Vec3::UnitX(), half, "x1"));
  s.walls.push_back(test::plane_wall(c + Vec3(0, -h, 0) + up, Vec3::UnitY(), half, "y0"));
  s.walls.push_back(test::plane_wall(c + Vec3(0, h, 0) + up, -Vec3::UnitY(), half, "y1"));
}

// A bed of n x n x layers bodies in a box of side n * 2.2 R (R the bounding radius) on a simple cubic
// lattice of spacing 2.2 R, randomly oriented and shifted sideways by up to 0.1 R (so that the bed does
// not settle into columns), with its lowest layer 0.1 R above the floor at z = 0.
// The box walls reach `height_factor` times the lattice height.
inline Scene bed_scene(const LoadedShape& l, int n, int layers, std::uint64_t seed,
                       const Vec3& origin = Vec3::Zero(), double height_factor = 1.5) {
  Scene s = empty_scene(l, "stress bed");
  const double r = l.shape.bounding_radius, a = 2.2 * r;
  add_box(s, origin, n * a, height_factor * layers * a);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.1 * r, 0.1 * r);
  for (int k = 0; k < layers; ++k) {
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        const Vec3 shift(jitter(rng), jitter(rng), 0.0);
        add_body(s, origin + shift + Vec3((i + 0.5) * a, (j + 0.5) * a, 1.1 * r + k * a),
                 random_rotation(rng));
      }
    }
  }
  return s;
}

// The World's bodies as the initial state of a new scene (contact springs are not carried over: a
// restarted bed loses its tangential history, which only matters for the first few contact times).
inline std::vector<BodyInit> snapshot(const World& w) {
  std::vector<BodyInit> out(w.body_count());
  for (std::size_t i = 0; i < w.body_count(); ++i) {
    out[i].template_index = w.template_index[i];
    out[i].position = w.position[i];
    out[i].orientation = w.orientation[i];
    out[i].velocity = w.velocity[i];
    out[i].angular_velocity = w.angular_velocity[i];
  }
  return out;
}

inline bool state_finite(const World& w) {
  for (std::size_t i = 0; i < w.body_count(); ++i) {
    if (!w.position[i].allFinite() || !w.velocity[i].allFinite() || !w.angular_velocity[i].allFinite() ||
        !w.orientation[i].coeffs().allFinite())
      return false;
  }
  return true;
}

inline double total_mass(const World& w) {
  double m = 0.0;
  for (double x : w.mass) m += x;
  return m;
}

// Highest and lowest point of the bodies' bounding spheres (m).
inline double top_height(const World& w) {
  double top = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < w.body_count(); ++i) top = std::max(top, w.position[i].z() + w.radius[i]);
  return top;
}

// What a run of a stress scene did: stopped by the solver's own checks (SimulationError), or ran to the
// end with its peak and final kinetic energy.
struct RunOutcome {
  bool refused = false;  // the solver threw SimulationError (runaway speed, NaN, overlap guard)
  std::string message;
  bool finite = true;
  double peak_energy = 0.0;   // J, over sampled steps
  double final_energy = 0.0;  // J
  double end_time = 0.0;      // s reached
};

// Runs `solver` for `duration` seconds, sampling the kinetic energy every `sample` steps.
inline RunOutcome run_for(Solver& solver, double duration, int sample = 10) {
  RunOutcome o;
  const auto steps = static_cast<std::int64_t>(std::llround(duration / solver.scene().time_step));
  try {
    for (std::int64_t k = 0; k < steps; ++k) {
      solver.step();
      if (k % sample == 0 || k + 1 == steps) o.peak_energy = std::max(o.peak_energy, solver.kinetic_energy());
    }
  } catch (const SimulationError& e) {
    o.refused = true;
    o.message = e.what();
  }
  o.finite = state_finite(solver.world());
  o.final_energy = solver.kinetic_energy();
  o.end_time = solver.world().time;
  return o;
}

// The largest stable step of a settled bed (issue 10), by bisection. A trial restarts the bed from its
// settled state at step dt (time.allow_coarse_step on, so that the start-up check does not refuse it)
// and runs it for `trial` seconds, and at least 2000 steps; it blew up if the solver stopped it
// (SimulationError), if the state is not finite, or if the kinetic energy ever exceeded that of lifting the
// whole bed by one bounding radius (an explosion: the settled bed holds a millionth of that).
struct StabilityProbe {
  Scene settled;                // the bed at rest, at the auto step
  double settled_energy = 0.0;  // J, kinetic, at the end of the settling
  double blow_up_energy = 0.0;  // J
  double trial = 0.1;           // s
};

inline StabilityProbe settle_bed(Scene bed, double settle, double trial) {
  Solver solver(bed, 1);
  for (std::int64_t k = 0, n = std::llround(settle / bed.time_step); k < n; ++k) solver.step();
  StabilityProbe p;
  bed.bodies = snapshot(solver.world());
  p.settled = std::move(bed);
  p.settled_energy = solver.kinetic_energy();
  p.blow_up_energy = total_mass(solver.world()) * p.settled.gravity.norm() * solver.world().radius.at(0);
  p.trial = trial;
  return p;
}

struct Trial {
  double dt = 0.0;
  bool blew_up = false;
  RunOutcome outcome;
};

inline Trial try_step(const StabilityProbe& p, double dt) {
  Scene s = p.settled;
  s.time_step = dt;
  s.allow_coarse_step = true;
  Solver solver(s, 1);
  Trial t;
  t.dt = dt;
  t.outcome = run_for(solver, std::max(p.trial, 2000.0 * dt), 1);
  t.blew_up = t.outcome.refused || !t.outcome.finite || t.outcome.peak_energy > p.blow_up_energy;
  return t;
}

// Doubles from `stable` until a trial blows up, then bisects (geometric mean) until the bracket is
// within `ratio`. Returns {largest stable, smallest unstable}; the second has dt = 0 if nothing up to
// 1024 times `stable` blew up, and both are the first trial if `stable` itself blew up.
inline std::pair<Trial, Trial> bisect_stable_step(const StabilityProbe& p, double stable,
                                                  double ratio = 1.02) {
  Trial lo = try_step(p, stable), hi;
  if (lo.blew_up) return {lo, lo};
  for (double dt = 2.0 * stable;; dt *= 2.0) {
    if (dt > 1024.0 * stable) return {lo, Trial{}};
    hi = try_step(p, dt);
    if (hi.blew_up) break;
    lo = hi;
  }
  while (hi.dt / lo.dt > ratio) {
    Trial mid = try_step(p, std::sqrt(lo.dt * hi.dt));
    (mid.blew_up ? hi : lo) = mid;
  }
  return {lo, hi};
}

// The same scene moved by `d` (m): walls, bodies, pour batches and the hopper probe. Gravity, wall
// motions (displacements) and everything else are relative and stay.
inline Scene shifted(Scene s, const Vec3& d) {
  for (Wall& w : s.walls) {
    for (Vec3& v : w.vertices) v += d;
  }
  for (BodyInit& b : s.bodies) b.position += d;
  for (InsertionBatch& batch : s.insertions) {
    batch.clear_below += d.z();
    for (BodyInit& b : batch.bodies) b.position += d;
  }
  s.probe.floor_z += d.z();
  s.probe.sink_z += d.z();
  return s;
}

// Largest distance between the bodies of two worlds with the same bodies, one moved by `d` (m).
inline double largest_displacement(const World& a, const World& b, const Vec3& d) {
  double worst = 0.0;
  for (std::size_t i = 0; i < std::min(a.body_count(), b.body_count()); ++i)
    worst = std::max(worst, (b.position[i] - d - a.position[i]).norm());
  return worst;
}

}  // namespace polydem::stress
