// Small polyhedron scenes built in code, in the manner of test_scenes.hpp: a floor, a cube or two, run,
// compare with the closed form.
#pragma once

#include <algorithm>
#include <memory>
#include <string>

#include "polydem/polyhedron_shape.hpp"
#include "polydem/scene.hpp"
#include "test_scenes.hpp"

namespace polydem::test {

// The paper's PS3 cube (meshes/cube.obj, reading A: vertices on the 25 mm sphere, edge 14.43 mm).
inline std::shared_ptr<const PolyhedronShape> cube_shape() {
  return std::make_shared<const PolyhedronShape>(
      PolyhedronShape::read(std::string(POLYDEM_SOURCE_DIR) + "/meshes/cube.obj"));
}

// Edge length of a cube template (m): the cube's volume is edge^3.
inline double cube_edge(const ShapeTemplate& t) {
  return std::cbrt(t.polyhedron->volume());
}

// Template 0 is the PE cube (rho = 950 kg/m^3, m = 2.857 g); the contact models are those of
// sphere_scene() (k_n = 1e5 N/m, e = 0.7, k_t = 2/7 k_n, mu = 0.3) and the contact points are `points`.
inline Scene polyhedron_scene(ContactPointMethod points = ContactPointMethod::kInsideVerticesAndEdgeCrossings,
                              double density = 950.0) {
  Scene s = sphere_scene();
  s.templates.clear();
  s.templates.push_back(make_polyhedron_template("cube", cube_shape(), density));
  s.polyhedron_contact.points.method = points;
  return s;
}

// Appends a template and returns its index.
inline int add_template(Scene& s, ShapeTemplate t) {
  s.templates.push_back(std::move(t));
  return static_cast<int>(s.templates.size()) - 1;
}

// A body whose mesh, as written in its file (for the cube: faces normal to the axes), is turned by
// `turn` (file frame -> world) and placed with its centre of mass at `position`. The body frame is the
// shape's principal frame, which for a cube need not be the file's, so the orientation is composed with
// input_rotation().
inline void add_polyhedron(Scene& s, int template_index, const Vec3& position,
                           const Quat& turn = Quat::Identity(), const Vec3& velocity = Vec3::Zero(),
                           const Vec3& angular_velocity = Vec3::Zero()) {
  BodyInit b;
  b.template_index = template_index;
  b.position = position;
  b.orientation = (turn * Quat(s.templates[template_index].polyhedron->input_rotation())).normalized();
  b.velocity = velocity;
  b.angular_velocity = angular_velocity;
  s.bodies.push_back(b);
}

// The lowest point of a body's surface along `axis`, relative to its centre of mass (m, <= 0).
inline double lowest_along(const Scene& s, const BodyInit& b, const Vec3& axis) {
  double low = 0.0;
  for (const Vec3& v : s.templates[b.template_index].polyhedron->vertices())
    low = std::min(low, axis.dot(b.orientation * v));
  return low;
}

// Sets the time step to the scene's shortest contact duration (rotational stiffness included, as the
// solver's check counts it) divided by `steps`.
inline void set_steps_per_contact(Scene& s, double steps) {
  s.time_step = shortest_contact(s).duration / steps;
}

// The angle a body has turned through since it had orientation `start` (rad).
inline double rotation_angle(const Quat& now, const Quat& start) {
  return Eigen::AngleAxisd(now * start.conjugate()).angle();
}

}  // namespace polydem::test
