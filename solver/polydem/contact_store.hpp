// The contact store: the history every contact carries from step to step, and the one owner of it (as
// Jolt's ContactConstraintManager owns its contact cache). It holds
//   - per pair kind (pair_kind.hpp) the candidate pairs of the last neighbour rebuild, sorted by (a, b),
//     with each pair's history: the tangential springs of its contact points and, for polyhedra, the
//     last common plane;
//   - per body, its contacts with the walls: springs keyed by wall feature, and for polyhedra the planes
//     of the wall prisms they met.
// It changes shape in three places only: merge (a rebuild: persisting pairs keep their history), remap
// (bodies removed: pairs of removed bodies go, the rest are renumbered in order) and add_bodies (the
// pour). Array indices are ranks of body ids, and both lists and remaps keep id order, so the pair order,
// hence every sum over pairs, is fixed for any thread count.
//
// Springs are keyed by what makes the contact point (a sub-sphere pair, a wall feature, a polyhedron's
// vertex or edge pair), so a spring follows its point while the set of points changes. A key that is
// gone at a step loses its spring (the contact has ended there).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "polydem/common_plane.hpp"
#include "polydem/pair_kind.hpp"
#include "polydem/types.hpp"

namespace polydem {

// The tangential spring of one contact point (Cundall-Strack displacement, m), keyed.
struct PointSpring {  // trivially constructible: lists of them are refilled every step
  std::uint64_t key;
  Vec3 spring;
};
using PointSprings = std::vector<PointSpring>;

// The spring stored under `key`, or zero for a new point.
inline Vec3 find_spring(const PointSpring* springs, std::size_t count, std::uint64_t key) {
  Vec3 s = Vec3::Zero();
  for (std::size_t k = 0; k < count; ++k) {
    if (springs[k].key == key) s = springs[k].spring;
  }
  return s;
}

// The history of a polyhedron pair (Hoehner et al. 2012, 3): the last common plane, which warm-starts
// the next search, and the tangential springs of its contact points.
struct PlaneHistory {
  CommonPlaneWarmStart warm;  // normal (a -> b), gap and FCP's cached features
  std::uint8_t valid = 0;     // 0: no plane yet (the bounding spheres were apart), start cold
};
struct PolyhedronHistory {
  PlaneHistory plane;
  PointSprings springs;
};

// The plane of a polyhedron's contact with one wall prism (polyhedron_wall.hpp), to warm-start it.
struct WallPlane {
  std::uint64_t key;          // wall << 32 | triangle
  CommonPlaneWarmStart warm;  // normal from the body to the wall
};

// A body's wall contacts: springs keyed by wall feature (sphere_wall.hpp, polyhedron_wall.hpp) and, for
// polyhedra, the prism planes.
struct WallHistory {
  PointSprings springs;
  std::vector<WallPlane> planes;
};

template <class History>
struct PairList {
  std::vector<std::uint32_t> a, b;  // array indices, a < b, sorted by (a, b)
  std::vector<History> history;
  std::size_t size() const { return a.size(); }
};

// The candidates of one rebuild per body-pair kind, each sorted by (a, b).
struct CandidatePairs {
  std::vector<std::uint32_t> a, b;
};
using PairCandidates = std::array<CandidatePairs, kBodyPairKindCount>;

// The numbering of force slots (one per contact side): the pair lists one after the other in pair-kind
// order, pair q of kind k owning slots 2 (first[k] + q) (body a) and 2 (first[k] + q) + 1 (body b),
// then one wall slot per body. The broad phase files each body's slots by it and the solver hands each
// kernel its range, so the two cannot disagree.
struct SlotLayout {
  std::array<std::size_t, kBodyPairKindCount + 1> first{};  // pair index where each kind's list starts
  std::size_t bodies = 0;
  std::size_t pair_slot(PairKind k) const { return 2 * first[index_of(k)]; }
  std::size_t wall_slot() const { return 2 * first[kBodyPairKindCount]; }
  std::size_t slot_count() const { return wall_slot() + bodies; }
};

class ContactStore {
 public:
  PairList<Vec3> sphere_sphere;    // one spring per pair (zero while apart)
  PairList<PointSprings> cluster;  // key: sub-sphere of a << 16 | sub-sphere of b
  PairList<PolyhedronHistory> polyhedron;
  PairList<PointSprings> sphere_polyhedron;  // key: contact sphere of the sphere or cluster
  std::vector<WallHistory> wall;             // per body

  // f(kind, list) for each pair list, in pair-kind order.
  template <class F>
  void for_each_pair_list(F&& f) {
    f(PairKind::kSphereSphere, sphere_sphere), f(PairKind::kCluster, cluster);
    f(PairKind::kPolyhedronPair, polyhedron), f(PairKind::kSpherePolyhedron, sphere_polyhedron);
  }
  template <class F>
  void for_each_pair_list(F&& f) const {
    const_cast<ContactStore*>(this)->for_each_pair_list([&](PairKind k, const auto& list) { f(k, list); });
  }

  // A rebuild: the candidates become the pair lists; pairs present before keep their history.
  void merge(PairCandidates&& candidates);
  // Bodies removed (keep[i] = 0): their pairs and wall history go, the rest is renumbered by new_index.
  void remap(const std::vector<std::uint8_t>& keep, const std::vector<std::uint32_t>& new_index);
  // `count` bodies appended: empty wall history for them.
  void add_bodies(std::size_t count) { wall.resize(wall.size() + count); }

  SlotLayout slot_layout() const;
  // Body a of pair p of kind k (for error messages).
  std::uint32_t first_body(PairKind k, std::size_t p) const;
};

}  // namespace polydem
