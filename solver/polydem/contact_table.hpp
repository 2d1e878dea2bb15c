// Contact coefficients per pair of templates and per template against the walls, computed once per
// scene: the dashpot c_n depends on the pair's reduced mass, so precomputing it keeps a sqrt and a log
// out of every contact evaluation.
#pragma once

#include <vector>

#include "polydem/contact_law.hpp"
#include "polydem/scene.hpp"

namespace polydem {

class ContactTable {
 public:
  explicit ContactTable(const Scene& scene);
  const ContactCoefficients& between(int template_a, int template_b) const {
    return particle_[template_a * templates_ + template_b];
  }
  const ContactCoefficients& with_wall(int template_index) const { return wall_[template_index]; }

 private:
  int templates_;
  std::vector<ContactCoefficients> particle_;
  std::vector<ContactCoefficients> wall_;
};

}  // namespace polydem
