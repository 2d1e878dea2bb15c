#include "polydem/scene.hpp"

#include <cmath>
#include <limits>
#include <sstream>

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
  return t;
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

double check_time_step(const Scene& scene) {
  double shortest = std::numeric_limits<double>::infinity();
  std::string which;
  for (std::size_t a = 0; a < scene.templates.size(); ++a) {
    const ShapeTemplate& ta = scene.templates[a];
    for (std::size_t b = a; b < scene.templates.size(); ++b) {
      const ShapeTemplate& tb = scene.templates[b];
      const double tc = contact_duration(scene.particle_particle, ta.mass * tb.mass / (ta.mass + tb.mass));
      if (tc < shortest) shortest = tc, which = ta.name + "-" + tb.name;
    }
    if (!scene.walls.empty()) {
      const double tc = contact_duration(scene.particle_wall, ta.mass);
      if (tc < shortest) shortest = tc, which = ta.name + "-wall";
    }
  }
  const double steps = shortest / scene.time_step;
  if (steps < kMinStepsPerContact && !scene.allow_coarse_step) {
    std::ostringstream msg;
    msg << input_location(scene.source, 0, "time.dt") << ": time step " << scene.time_step
        << " s resolves the shortest contact (" << which << ", t_c = " << shortest << " s) with only "
        << steps << " steps; at least " << kMinStepsPerContact
        << " are needed (dt <= " << shortest / kMinStepsPerContact
        << " s), or set time.allow_coarse_step = true";
    throw InputError(msg.str());
  }
  return shortest;
}

}  // namespace polydem
