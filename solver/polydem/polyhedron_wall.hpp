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
// The group's force is the weighted mean of its point forces (patch_force.hpp), as for polyhedron pairs;
// different facets add.
// The prism depth makes a wall as thick as that behind its face (it matters only at free edges, e.g. the
// orifice rim); the overlap guard stops runs long before a vertex could pass through a prism.
#pragma once

#include <array>
#include <memory>
#include <vector>

#include "polydem/broad_phase.hpp"
#include "polydem/contact_table.hpp"
#include "polydem/overlap_guard.hpp"
#include "polydem/parallel.hpp"
#include "polydem/polyhedron_pair.hpp"
#include "polydem/scene.hpp"
#include "polydem/world.hpp"

namespace polydem {

struct WallPrism {
  std::shared_ptr<const PolyhedronShape> shape;
  std::vector<Vec3> rest_vertices;  // m, world positions at zero wall offset, in shape vertex order
  Vec3 centroid = Vec3::Zero();     // m, the shape's body origin at zero offset
  Mat3 rotation = Mat3::Identity();
  Vec3 normal = Vec3::UnitZ();   // the wall triangle's unit normal (towards the bodies)
  std::array<Vec3, 3> triangle;  // m, the wall triangle at zero offset
  int facet = 0;
  std::uint64_t key_salt = 0;         // wall << 18 | triangle, for point-spring keys
  std::vector<char> interior_vertex;  // per shape vertex: inside the facet, not on its boundary
  std::vector<char> interior_edge;    // per shape edge: an edge between two triangles of the facet
};

// [wall][triangle]
using WallPrisms = std::vector<std::vector<WallPrism>>;

WallPrisms build_wall_prisms(const std::vector<Wall>& walls, double depth);

// Writes force[i], torque[i] of every polyhedron body (other bodies are left alone).
void collide_polyhedron_wall(World& world, const WallPrisms& prisms,
                             const std::vector<ShapeTemplate>& templates, const NeighbourLists& lists,
                             const ContactTable& table, const PolyhedronContact& settings, MultiContact mode,
                             double dt, const Parallelism& parallel, std::vector<Vec3>& force,
                             std::vector<Vec3>& torque, OverlapGuard& guard, PolyhedronWork& work);

}  // namespace polydem
