// Narrow phase for polyhedron-polyhedron pairs (Hoehner et al. 2012, 3).
//
// Per candidate pair: bounding spheres first; then the last step's plane: if the bodies are apart along
// its normal (g(n) > 0, one pass over the vertices), they are apart, since max g >= g(n), and the search
// is skipped; otherwise the common plane (Cundall or FCP, warm-started from the plane and FCP's cached
// features kept in the pair's history), then the contact points (#1 or #2) on it.
//
// Force, approach #2: the weighted mean of the point forces, each point with the overlap -g, its own
// velocity and its own tangential spring (polyhedron_patch.hpp; why in solver/DESIGN.md, "Polyhedra").
// Summation (particles.multi_contact = sum) multiplies the pair force and moments by the number of points.
//
// Approach #1 as the paper has it: one force from the law at the centroid of all points with one spring,
// applied to each body at the centroid of its *own* penetrating vertices ("each polyhedron is checked
// separately", 3): forces balance, moments do not, and that is what keeps the paper's Fig. 5 cube from
// tipping.
#pragma once

#include "polydem/pair_kernel.hpp"

namespace polydem {

// PairKind::kPolyhedronPair. Pairs deeper than the guard's fraction of the smaller bounding radius are
// reported by pair index.
LawKernels polyhedron_pair_kernels();

}  // namespace polydem
