#include "polydem/contact_table.hpp"

namespace polydem {

namespace {

ContactCoefficients coefficients(const ContactModel& model, double reduced_mass) {
  return {model.normal_stiffness, normal_damping(model, reduced_mass), model.tangential_stiffness,
          model.friction};
}

}  // namespace

ContactTable::ContactTable(const Scene& scene) : templates_(static_cast<int>(scene.templates.size())) {
  for (const ShapeTemplate& a : scene.templates) {
    for (const ShapeTemplate& b : scene.templates)
      particle_.push_back(coefficients(scene.particle_particle, a.mass * b.mass / (a.mass + b.mass)));
    wall_.push_back(coefficients(scene.particle_wall, a.mass));
  }
}

}  // namespace polydem
