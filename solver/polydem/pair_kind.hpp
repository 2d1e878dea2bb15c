// Pair kinds: which kernel resolves the contact of two bodies, or of a body and the wall triangles in its
// reach, chosen from the bodies' shape kinds by one table (as Box2D registers one manifold function per
// [shape][shape] cell in contact.c). The broad phase sorts candidate pairs into a list per kind with
// it; the solver runs the kinds' kernels in this order, which is also the order of their force slots.
#pragma once

#include <array>
#include <cstdint>

#include "polydem/scene.hpp"

namespace polydem {

enum class PairKind : std::uint8_t {
  kSphereSphere,      // two spheres (sphere_sphere.cpp)
  kCluster,           // a cluster with a sphere or a cluster (multi_sphere.cpp)
  kPolyhedronPair,    // two polyhedra, through the common plane (polyhedron_pair.cpp)
  kSpherePolyhedron,  // a sphere or a cluster with a polyhedron (sphere_polyhedron.cpp)
  kSphereWall,        // a sphere or a cluster with the walls (sphere_wall.cpp)
  kPolyhedronWall,    // a polyhedron with the walls, as prisms (polyhedron_wall.cpp)
};
inline constexpr int kPairKindCount = 6;
// The first kinds pair two bodies and keep a pair list; the others pair one body with the walls.
inline constexpr int kBodyPairKindCount = 4;

inline constexpr int kShapeKindCount = 3;

inline constexpr int index_of(PairKind k) {
  return static_cast<int>(k);
}
inline constexpr bool is_wall_kind(PairKind k) {
  return index_of(k) >= kBodyPairKindCount;
}

// [kind of a][kind of b]: symmetric, so the pair (a, b) keeps a < b whatever its shapes.
inline constexpr std::array<std::array<PairKind, kShapeKindCount>, kShapeKindCount> kPairKindTable = {{
    // b: sphere, cluster, polyhedron
    {PairKind::kSphereSphere, PairKind::kCluster, PairKind::kSpherePolyhedron},             // a: sphere
    {PairKind::kCluster, PairKind::kCluster, PairKind::kSpherePolyhedron},                  // a: cluster
    {PairKind::kSpherePolyhedron, PairKind::kSpherePolyhedron, PairKind::kPolyhedronPair},  // a: polyhedron
}};
inline constexpr std::array<PairKind, kShapeKindCount> kWallKindTable = {
    PairKind::kSphereWall, PairKind::kSphereWall, PairKind::kPolyhedronWall};

inline constexpr PairKind pair_kind(ShapeKind a, ShapeKind b) {
  return kPairKindTable[static_cast<int>(a)][static_cast<int>(b)];
}
inline constexpr PairKind wall_kind(ShapeKind a) {
  return kWallKindTable[static_cast<int>(a)];
}

}  // namespace polydem
