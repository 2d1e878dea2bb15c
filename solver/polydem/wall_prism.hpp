// Wall triangles as prisms, so polyhedra meet walls through the same common plane as each other
// (Hoehner et al. 2012, 3, with walls as bodies; polyhedron_wall.hpp). Each triangle is swept back along
// its normal by the prism depth into a convex polyhedron, built once per scene, with the facet
// structure the polyhedron-wall kernel needs to drop contact points that only the triangulation makes.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "polydem/polyhedron_shape.hpp"
#include "polydem/types.hpp"
#include "polydem/wall_mesh.hpp"

namespace polydem {

struct WallPrism {
  std::shared_ptr<const PolyhedronShape> shape;
  std::vector<Vec3> rest_vertices;  // m, world positions at zero wall offset, in shape vertex order
  Vec3 centroid = Vec3::Zero();     // m, the shape's body origin at zero offset
  Mat3 rotation = Mat3::Identity();
  Vec3 normal = Vec3::UnitZ();   // the wall triangle's unit normal (towards the bodies)
  std::array<Vec3, 3> triangle;  // m, the wall triangle at zero offset
  // Unit normals of the triangle's edges k -> k + 1 in its plane, pointing into it.
  std::array<Vec3, 3> edge_inward;
  double depth = 0.0;  // m, how far the triangle is swept back
  int facet = 0;
  std::uint64_t key_salt = 0;         // wall << 18 | triangle, for point-spring keys
  std::vector<char> interior_vertex;  // per shape vertex: inside the facet, not on its boundary
  std::vector<char> interior_edge;    // per shape edge: an edge between two triangles of the facet
};

// [wall][triangle]
using WallPrisms = std::vector<std::vector<WallPrism>>;

// A ball inside the prism under the point x (world, wall offset `offset`): centred on the prism's
// mid-plane below x, as large as the prism's depth and the distance to the triangle's edges allow; radius
// <= 0 when x is not over the triangle. For FCP's sphere bound (common_plane.hpp, PolyhedronView), where
// the inscribed sphere about a large thin prism's centroid, far from the body, rules out nothing.
double ball_under(const WallPrism& prism, const Vec3& offset, const Vec3& x, Vec3& centre);

// Throws InputError for a wall of 2^18 triangles or more (point-spring keys hold the triangle in 18 bits).
WallPrisms build_wall_prisms(const std::vector<Wall>& walls, double depth);

}  // namespace polydem
