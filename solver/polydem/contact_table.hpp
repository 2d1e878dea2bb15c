// Contact coefficients per pair of templates and per template against the walls, computed once per
// scene for the law of each contact model: the dashpot depends on the pair's reduced mass, so
// precomputing it keeps a sqrt and a log out of every contact evaluation.
#pragma once

#include <tuple>
#include <vector>

#include "polydem/contact_laws.hpp"
#include "polydem/scene.hpp"

namespace polydem {

template <class Law>
class ContactTable {
 public:
  using Coefficients = typename Law::Coefficients;
  ContactTable() = default;
  // The particle-particle table when the scene's particle model uses this law, the wall table when its
  // wall model does (both may).
  explicit ContactTable(const Scene& scene) : templates_(static_cast<int>(scene.templates.size())) {
    const bool particles = law_index(scene.particle_particle.law) == kLawPosition<Law>;
    const bool walls = law_index(scene.particle_wall.law) == kLawPosition<Law>;
    for (const ShapeTemplate& a : scene.templates) {
      for (const ShapeTemplate& b : scene.templates) {
        if (particles)
          particle_.push_back(
              Law::coefficients(scene.particle_particle, a.mass * b.mass / (a.mass + b.mass)));
      }
      if (walls) wall_.push_back(Law::coefficients(scene.particle_wall, a.mass));
    }
  }
  const Coefficients& between(int template_a, int template_b) const {
    return particle_[template_a * templates_ + template_b];
  }
  const Coefficients& with_wall(int template_index) const { return wall_[template_index]; }

 private:
  int templates_ = 0;
  std::vector<Coefficients> particle_;
  std::vector<Coefficients> wall_;
};

template <class Laws>
class ContactTablesOf;
// The tables of every law in ContactLaws (empty for the laws the scene does not use).
template <class... Laws>
class ContactTablesOf<std::tuple<Laws...>> {
 public:
  explicit ContactTablesOf(const Scene& scene) : tables_(ContactTable<Laws>(scene)...) {}
  template <class Law>
  const ContactTable<Law>& get() const {
    return std::get<ContactTable<Law>>(tables_);
  }

 private:
  std::tuple<ContactTable<Laws>...> tables_;
};
using ContactTables = ContactTablesOf<ContactLaws>;

}  // namespace polydem
