// Small scenes built in code, so a test reads as: a floor, a sphere, run, compare with the closed form.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "polydem/scene.hpp"
#include "polydem/scene_loader.hpp"
#include "polydem/solver.hpp"

namespace polydem::test {

// PE sphere of docs/hoehner2012.md: d = 25 mm, rho = 950 kg/m^3, k_n = 1e5 N/m, e = 0.7, k_t = 2/7 k_n.
inline Scene sphere_scene(double diameter = 0.025, double density = 950.0) {
  Scene s;
  s.source = "test scene";
  s.templates.push_back(make_sphere_template("sphere", diameter / 2.0, density));
  ContactModel m;
  m.normal_stiffness = 1e5;
  m.tangential_stiffness = 2.0 / 7.0 * 1e5;
  m.restitution = 0.7;
  m.friction = 0.3;
  s.particle_particle = m;
  s.particle_wall = m;
  s.probe.floor_z = -1e9;
  s.probe.sink_z = -2e9;
  return s;
}

// A square plane of half-size `half` through `center`, normal `normal`, split into two triangles along
// a diagonal that passes through the centre (so a body at the centre sits on the shared edge).
inline Wall plane_wall(const Vec3& center, const Vec3& normal, double half,
                       const std::string& name = "plane") {
  const Vec3 n = normal.normalized();
  // In-plane axes from the coordinate axis least aligned with n, so axis-normal planes are axis-aligned.
  int least = 0;
  for (int k = 1; k < 3; ++k) least = std::abs(n[k]) < std::abs(n[least]) ? k : least;
  const Vec3 u = Vec3::Unit(least).cross(n).normalized(), v = n.cross(u);
  std::vector<Vec3> vertices = {center + half * (-u - v), center + half * (u - v), center + half * (u + v),
                                center + half * (-u + v)};
  return build_wall(name, vertices, {{0, 1, 2}, {0, 2, 3}}, "test");
}

inline void add_sphere(Scene& s, const Vec3& position, const Vec3& velocity = Vec3::Zero(),
                       const Vec3& angular_velocity = Vec3::Zero()) {
  BodyInit b;
  b.position = position;
  b.velocity = velocity;
  b.angular_velocity = angular_velocity;
  s.bodies.push_back(b);
}

// The committed design-1 scene with overrides, for hopper-level tests.
inline Scene design1(const std::vector<std::string>& overrides) {
  return load_scene(std::string(POLYDEM_SOURCE_DIR) + "/hoppers/design1.cfg", overrides);
}

// A small, quick hopper: 1.5 kg of spheres, gate opening early.
inline std::vector<std::string> small_hopper_overrides(double end_time) {
  return {"fill.mass=1.5", "hopper.gate_open_start=0.25", "hopper.gate_open_end=0.35",
          "time.end_time=" + std::to_string(end_time), "output.frame_interval=0.05"};
}

// 1.5 kg of spheres in design 1 behind an orifice narrower than a sphere: nothing can leave, so the flow
// "stops" as soon as the bed is still and the earliest time (0.7 s) has come.
inline std::vector<std::string> clogged_hopper_overrides(double end_time) {
  return {"fill.mass=1.5",
          "hopper.orifice_side=0.02",
          "hopper.gate_open_start=0.35",
          "hopper.gate_open_end=0.4",
          "stop.margin=0.3",
          "stop.idle_time=0.2",
          "time.end_time=" + std::to_string(end_time)};
}

}  // namespace polydem::test
