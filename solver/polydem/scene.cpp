#include "polydem/scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "polydem/contact_laws.hpp"
#include "polydem/error.hpp"

namespace polydem {

ShapeTemplate make_sphere_template(std::string name, double radius, double density) {
  ShapeTemplate t;
  t.name = std::move(name);
  t.kind = ShapeKind::kSphere;
  t.radius = radius;
  t.bounding_radius = radius;
  t.density = density;
  t.mass = density * 4.0 / 3.0 * kPi * radius * radius * radius;
  t.principal_inertia = Vec3::Constant(0.4 * t.mass * radius * radius);
  t.sphere_centers = {Vec3::Zero()};
  t.sphere_radii = {radius};
  t.rotation_free = true;
  return t;
}

ShapeTemplate make_cluster_template(std::string name, std::vector<Vec3> centers, std::vector<double> radii,
                                    double density, double mass, const Vec3& principal_inertia) {
  if (centers.size() == 1 && centers[0].isZero(0.0)) {
    ShapeTemplate t = make_sphere_template(std::move(name), radii[0], density);
    t.kind = ShapeKind::kCluster;
    return t;
  }
  ShapeTemplate t;
  t.name = std::move(name);
  t.kind = ShapeKind::kCluster;
  t.density = density;
  t.mass = mass;
  t.principal_inertia = principal_inertia;
  for (std::size_t k = 0; k < centers.size(); ++k) {
    t.radius = std::max(t.radius, radii[k]);
    t.bounding_radius = std::max(t.bounding_radius, centers[k].norm() + radii[k]);
  }
  t.sphere_centers = std::move(centers);
  t.sphere_radii = std::move(radii);
  t.rotation_free = false;
  return t;
}

ShapeTemplate make_polyhedron_template(std::string name, std::shared_ptr<const PolyhedronShape> shape,
                                       double density) {
  ShapeTemplate t;
  t.name = std::move(name);
  t.kind = ShapeKind::kPolyhedron;
  t.bounding_radius = shape->bounding_radius();
  t.radius = t.bounding_radius;
  t.density = density;
  const PolyhedronMass m = shape->mass_properties(density);
  t.mass = m.mass;
  t.principal_inertia = m.principal_inertia;
  t.rotation_free = false;
  std::ostringstream s;
  s << "template " << t.name << ": polyhedron " << shape->label() << ", " << shape->triangle_count()
    << " triangles, " << shape->vertex_count() << " vertices, " << shape->face_count() << " faces, "
    << shape->edge_count() << " edges; volume " << shape->volume() << " m^3, mass " << t.mass
    << " kg, bounding radius " << t.bounding_radius << " m, principal inertia " << t.principal_inertia.x()
    << " " << t.principal_inertia.y() << " " << t.principal_inertia.z() << " kg m^2";
  t.summary = s.str();
  t.polyhedron = std::move(shape);
  return t;
}

double wall_prism_depth(const Scene& scene) {
  double smallest = std::numeric_limits<double>::infinity();
  for (const ShapeTemplate& t : scene.templates) {
    if (t.kind == ShapeKind::kPolyhedron) smallest = std::min(smallest, t.bounding_radius);
  }
  if (!std::isfinite(smallest)) return 0.0;
  return scene.polyhedron_contact.wall_prism_depth > 0.0 ? scene.polyhedron_contact.wall_prism_depth
                                                         : 0.5 * smallest;
}

double normal_damping(const ContactModel& model, double reduced_mass) {
  const double log_e = std::log(model.restitution);
  return -2.0 * log_e * std::sqrt(reduced_mass * model.normal_stiffness) /
         std::sqrt(kPi * kPi + log_e * log_e);
}

double contact_duration(const ContactModel& model, double reduced_mass) {
  const double omega0_sq = model.normal_stiffness / reduced_mass;
  const double gamma = normal_damping(model, reduced_mass) / (2.0 * reduced_mass);
  return kPi / std::sqrt(omega0_sq - gamma * gamma);
}

namespace {

// The contact duration of the model's law (contact_law.hpp) for reduced mass m and effective radius R*.
double law_contact_duration(const ContactModel& model, double reduced_mass, double radius) {
  return with_contact_law(
      model.law, [&](auto law) { return decltype(law)::contact_duration(model, reduced_mass, radius); });
}

// The mass a contact at the body's surface effectively moves: for a rotating body a push at lever arm L
// accelerates the surface like a mass I_min / L^2, which for elongated clusters is less than m.
double effective_mass(const ShapeTemplate& t) {
  if (t.rotation_free) return t.mass;
  const double lever = t.bounding_radius;
  return std::min(t.mass, t.principal_inertia.minCoeff() / (lever * lever));
}

}  // namespace

ShortestContact shortest_contact(const Scene& scene) {
  double shortest = std::numeric_limits<double>::infinity();
  std::string which;
  for (std::size_t a = 0; a < scene.templates.size(); ++a) {
    const ShapeTemplate& ta = scene.templates[a];
    for (std::size_t b = a; b < scene.templates.size(); ++b) {
      const ShapeTemplate& tb = scene.templates[b];
      const double ma = effective_mass(ta), mb = effective_mass(tb);
      const double tc = law_contact_duration(
          scene.particle_particle, ma * mb / (ma + mb),
          ta.bounding_radius * tb.bounding_radius / (ta.bounding_radius + tb.bounding_radius));
      if (tc < shortest) shortest = tc, which = ta.name + "-" + tb.name;
    }
    if (!scene.walls.empty()) {
      const double tc = law_contact_duration(scene.particle_wall, effective_mass(ta), ta.bounding_radius);
      if (tc < shortest) shortest = tc, which = ta.name + "-wall";
    }
  }
  return {shortest, which};
}

double check_time_step(const Scene& scene) {
  const auto [shortest, which] = shortest_contact(scene);
  const double steps = shortest / scene.time_step;
  if (steps < kMinStepsPerContact && !scene.allow_coarse_step) {
    std::ostringstream msg;
    msg << input_location(scene.source, 0, "time.dt") << ": time step " << scene.time_step
        << " s resolves the shortest contact (" << which << ", t_c = " << shortest << " s) with only "
        << steps << " steps; at least " << kMinStepsPerContact
        << " are needed (dt <= " << shortest / kMinStepsPerContact
        << " s), set time.dt = auto, or set time.allow_coarse_step = true";
    throw InputError(msg.str());
  }
  return shortest;
}

}  // namespace polydem
