// Narrow phase for a sphere or a cluster against a polyhedron, so mixed scenes run.
//
// A contact sphere (centre c, radius r) against a convex polyhedron is exact without a common plane: if c
// is outside, the closest point of the polyhedron lies on a face whose plane c is in front of, so the
// nearest point over those faces (fan-triangulated) gives the distance; if c is inside, the face plane
// nearest to c gives the overlap r + depth and the normal. One tangential spring per contact sphere; a
// cluster's touches with the polyhedron combine as the mean (or sum) over its touching contact
// spheres, as cluster pairs do (multi_sphere.hpp).
#pragma once

#include "polydem/common_plane.hpp"
#include "polydem/pair_kernel.hpp"

namespace polydem {

// Nearest point of a convex polyhedron to x and the signed distance (m, < 0 inside); `normal` is the
// unit outward direction from the polyhedron towards x.
struct PolyhedronDistance {
  double distance;
  Vec3 point;
  Vec3 normal;
};
PolyhedronDistance distance_to_polyhedron(const PolyhedronView& body, const Vec3& x);

// PairKind::kSpherePolyhedron. Pairs deeper than the guard's fraction are reported by pair index.
LawKernels sphere_polyhedron_kernels();

}  // namespace polydem
