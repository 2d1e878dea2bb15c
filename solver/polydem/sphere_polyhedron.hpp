// Narrow phase for a sphere or a cluster against a polyhedron, so mixed scenes run.
//
// A contact sphere (centre c, radius r) against a convex polyhedron is exact without a common plane: if c
// is outside, the closest point of the polyhedron lies on a face whose plane c is in front of, so the
// nearest point over those faces (fan-triangulated) gives the distance; if c is inside, the face plane
// nearest to c gives the overlap r + depth and the normal. One tangential spring per contact sphere; a
// cluster's touches with the polyhedron combine as the mean (or sum) over its touching contact
// spheres, as cluster pairs do (multi_sphere.hpp).
#pragma once

#include <vector>

#include "polydem/contact_table.hpp"
#include "polydem/overlap_guard.hpp"
#include "polydem/parallel.hpp"
#include "polydem/scene.hpp"
#include "polydem/sphere_sphere.hpp"
#include "polydem/world.hpp"

namespace polydem {

// Nearest point of a convex polyhedron to x and the signed distance (m, < 0 inside); `normal` is the
// unit outward direction from the polyhedron towards x.
struct PolyhedronDistance {
  double distance;
  Vec3 point;
  Vec3 normal;
};
PolyhedronDistance distance_to_polyhedron(const PolyhedronView& body, const Vec3& x);

// Writes slots out[2p] (body a) and out[2p + 1] (body b) for every pair p of
// world.sphere_polyhedron_pairs. Pairs deeper than the guard's fraction are reported by pair index.
void collide_sphere_polyhedron(World& world, const std::vector<ShapeTemplate>& templates,
                               const ContactTable& table, MultiContact mode, double dt,
                               const Parallelism& parallel, BodyContribution* out, OverlapGuard& guard);

}  // namespace polydem
