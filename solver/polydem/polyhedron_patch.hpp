// The patch of one polyhedron contact (approach #2), shared by polyhedron pairs and polyhedron-wall
// contacts: its points, their weights and their spring keys. See solver/DESIGN.md, "Polyhedra", for the
// model and why.
//
// The pair's force and moment are the mean of the point forces and moments (Hoehner et al. 2012, eqs.
// 7-8), each point with the paper's overlap -g (the same at every point, so the normal force's magnitude
// is continuous and a flat face rests at m g / k_n), its own relative velocity and its own tangential
// spring (so a face in contact resists twisting and rocking by friction and damping). The mean is
// weighted by each point's local overlap, the length of the normal line through the point that lies
// inside both bodies: with equal weights a cube rocking on a face by less than overlap / edge feels its
// force at the face centre, with no restoring moment, and the point of application jumps when a corner
// leaves. Measured: a tilted landing never came to rest and a 3 degree tilted face impact gained 71 %
// energy. With the weights a lifting corner fades out of the mean continuously. The assembler
// (contact_assembler.hpp, GroupRule::kWeightedMean) turns the patch into the force.
#pragma once

#include <cstdint>
#include <vector>

#include "polydem/common_plane.hpp"
#include "polydem/contact_points.hpp"

namespace polydem {

// One face of a body in world space, with its rate along the contact normal n: what the weights of all
// points of one contact share, computed once per contact (world_faces) rather than once per point.
struct WorldFace {
  Vec3 normal;         // outward unit normal, world
  const Vec3* vertex;  // a world vertex of the face
  double rate;         // normal . n
};

// Replaces `out` with the faces of `body` for contact normal n.
void world_faces(const PolyhedronView& body, const Vec3& n, std::vector<WorldFace>& out);

// Length of the line p + s n (n unit, the n of world_faces) that lies inside both bodies (m), 0 if it
// misses either; faces are widened by `tolerance` (m) so points on an edge of both, as in Fig. 5, count.
double overlap_along_normal(const std::vector<WorldFace>& a, const std::vector<WorldFace>& b, const Vec3& p,
                            double tolerance);

// The key of a contact point's spring: which features made it (contact_points.hpp), plus `salt` (a wall
// triangle), so the spring follows the point from step to step.
inline std::uint64_t point_key(const ContactPoint& p, std::uint64_t salt = 0) {
  return (salt << 40) | (static_cast<std::uint64_t>(p.source) << 36) |
         (static_cast<std::uint64_t>(p.feature_a + 1) << 18) | static_cast<std::uint64_t>(p.feature_b + 1);
}

struct PatchPoint {
  Vec3 position;  // m
  double weight;  // >= 0
  std::uint64_t key;
};

}  // namespace polydem
