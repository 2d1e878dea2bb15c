// Initial placement of the fill: a jittered lattice inside the hopper, bottom layer first, so that no two
// bodies overlap at t = 0 (sites are a bounding diameter apart) and the bed settles from a short drop.
// Bodies whose orientation matters get a uniformly random one.
//
// When the lattice cannot hold the whole mass (15 kg of small bodies such as cubes, whose bounding
// spheres are much larger than their volume), the rest is poured: the top `pour_height` of the lattice is
// the insertion region, and the remaining bodies enter it in batches, each once the settling bed has
// sunk below the region (Scene::insertions, the way LIGGGHTS' fix insert/pack refills a region). The
// lattice falls and compacts by a factor 2-3 as it settles, so a region of a third of the box empties
// long before the gate opens.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "polydem/hopper_geometry.hpp"
#include "polydem/scene.hpp"

namespace polydem {

// Cubic: one site per spacing^3. Fcc (face-centred cubic): sqrt(2) times denser at the same
// nearest-neighbour distance.
enum class FillLattice { kCubic, kFcc };

struct FillSpec {
  FillLattice lattice = FillLattice::kFcc;
  double mass = 15.0;  // kg; the body count is round(mass / body mass)
  std::uint64_t seed = 1;
  double spacing_factor = 1.1;  // lattice spacing / body diameter, > 1
  double jitter = 0.8;          // fraction of the free gap used for random displacement, in [0, 1)
  double clearance = 1e-3;      // m: minimum distance between a body and a wall (or the bed) on entry
  bool pour = true;             // pour what the lattice cannot hold; false: that is an error
  double pour_height = 0.3;     // m: height of the insertion region at the top of the lattice
};

struct FillPlan {
  std::vector<BodyInit> initial;        // on the lattice at t = 0
  std::vector<InsertionBatch> batches;  // poured later, in order
  std::size_t body_count() const;
};

// The depth above the lowest interior point z_low at which `solid_volume` of bodies packed at
// `solid_fraction` would stand: the loader's estimate of the settled bed (the run driver measures the
// real one when the gate starts to open). NaN for an interior that is not bounded by the box and pyramid
// planes of hopper_geometry.
double bed_depth_estimate(const std::vector<HalfSpace>& interior, double z_low, double solid_volume,
                          double solid_fraction);

// Throws InputError (naming `mass_key`) when the lattice cannot hold the requested bodies and pouring is
// off, or when the insertion region holds no site.
FillPlan fill_hopper(const FillSpec& spec, const ShapeTemplate& shape, int template_index,
                     const std::vector<HalfSpace>& interior, const std::vector<Wall>& walls,
                     const std::string& mass_key);

}  // namespace polydem
