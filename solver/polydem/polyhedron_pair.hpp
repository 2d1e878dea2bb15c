// Narrow phase for polyhedron-polyhedron pairs (Hoehner et al. 2012, 3).
//
// Per candidate pair: bounding spheres first; then the last step's plane: if the bodies are apart along
// its normal (g(n) > 0, one pass over the vertices), they are apart, since max g >= g(n), and the search
// is skipped; otherwise the common plane (Cundall or FCP, warm-started from the plane and FCP's cached
// features kept in the pair's history), then the contact points (#1 or #2) on it.
//
// Force, approach #2: the weighted mean of the point forces, each point with the overlap -g, its own
// velocity and its own tangential spring (patch_force.hpp; why in solver/DESIGN.md, "Polyhedra").
// Summation (particles.multi_contact = sum) multiplies the pair force and moments by the number of points.
//
// Approach #1 as the paper has it: one force from the law at the centroid of all points with one spring,
// applied to each body at the centroid of its *own* penetrating vertices ("each polyhedron is checked
// separately", 3): forces balance, moments do not, and that is what keeps the paper's Fig. 5 cube from
// tipping.
#pragma once

#include <vector>

#include "polydem/contact_table.hpp"
#include "polydem/overlap_guard.hpp"
#include "polydem/parallel.hpp"
#include "polydem/scene.hpp"
#include "polydem/sphere_sphere.hpp"
#include "polydem/world.hpp"

namespace polydem {

// Work counters of the polyhedron kernels, summed over a run (for the profile and the benchmarks).
struct PolyhedronWork {
  std::int64_t candidates = 0;      // pairs (body-triangle pairs) tested past the bounding spheres
  std::int64_t plane_queries = 0;   // common-plane searches (the rest were apart along the last plane)
  std::int64_t touching = 0;        // of which found an overlap
  std::int64_t contact_points = 0;  // points over the touching pairs
};

// Writes slots out[2p] (body a) and out[2p + 1] (body b) for every pair p of world.polyhedron_pairs.
// Pairs deeper than the guard's fraction of the smaller bounding radius are reported by pair index.
void collide_polyhedron_pairs(World& world, const std::vector<ShapeTemplate>& templates,
                              const ContactTable& table, const PolyhedronContact& settings, MultiContact mode,
                              double dt, const Parallelism& parallel, BodyContribution* out,
                              OverlapGuard& guard, PolyhedronWork& work);

}  // namespace polydem
