// Narrow phase for polyhedra against wall triangles (Hoehner et al. 2012, 3, with walls as bodies).
//
// Each wall triangle becomes a thin prism behind the wall (the triangle swept back along its normal by
// the prism depth), a convex polyhedron, so the same common-plane search and contact points serve
// polyhedron-wall contacts, moving gate included. A flat body face resting across several triangles of
// one facet (a floor split in two) must feel one contact, not one per triangle, so the triangle contacts
// are grouped per (body, facet):
//   - the group's normal and overlap are those of its deepest triangle contact, and every triangle of the
//     group is met along that normal: a neighbouring triangle's own best plane may be its prism's side
//     face (a sliver of the body over it, where the side is the shallower way out), a ghost of the
//     triangulation;
//   - approach #2 points that exist only because of the triangulation are dropped: crossings with edges
//     inside the facet and the facet's interior vertices. What is left are the points #2 would find
//     against the facet as one body;
//   - approach #1 keeps the body's own vertices beyond the plane, each once.
// The group's force is the weighted mean of its point forces (polyhedron_patch.hpp), as for polyhedron
// pairs; different facets add.
// The prism depth makes a wall as thick as that behind its face (it matters only at free edges, e.g. the
// orifice rim); the overlap guard stops runs long before a vertex could pass through a prism.
#pragma once

#include "polydem/pair_kernel.hpp"

namespace polydem {

// PairKind::kPolyhedronWall: writes the slot of every polyhedron body (other bodies are left alone).
// Bodies deeper than the guard's fraction of their bounding radius are reported by array index.
LawKernels polyhedron_wall_kernels();

}  // namespace polydem
