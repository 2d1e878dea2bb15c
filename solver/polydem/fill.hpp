// Initial placement of the fill: a jittered cubic lattice inside the hopper, bottom layer first, so that
// no two bodies overlap at t = 0 (sites are a bounding diameter apart) and the bed settles from a short
// drop. Bodies whose orientation matters get a uniformly random one.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "polydem/hopper_geometry.hpp"
#include "polydem/scene.hpp"

namespace polydem {

// Cubic: one site per spacing^3. Fcc (face-centred cubic): sqrt(2) times denser at the same
// nearest-neighbour distance, which lets 15 kg of small bodies (CLS3, cubes) fit in the 1 m box.
enum class FillLattice { kCubic, kFcc };

struct FillSpec {
  FillLattice lattice = FillLattice::kFcc;
  double mass = 15.0;  // kg; the body count is round(mass / body mass)
  std::uint64_t seed = 1;
  double spacing_factor = 1.1;  // lattice spacing / body diameter, > 1
  double jitter = 0.8;          // fraction of the free gap used for random displacement, in [0, 1)
  double clearance = 1e-3;      // m: minimum distance between a body and a wall at t = 0
};

// Throws InputError (naming `mass_key`) when the lattice cannot hold the requested bodies.
std::vector<BodyInit> fill_lattice(const FillSpec& spec, const ShapeTemplate& shape, int template_index,
                                   const std::vector<HalfSpace>& interior, const std::vector<Wall>& walls,
                                   const std::string& mass_key);

}  // namespace polydem
