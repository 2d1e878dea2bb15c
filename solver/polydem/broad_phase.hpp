// Broad phase: a uniform cell grid turned into Verlet lists. Every pair of bodies whose bounding spheres
// are closer than the skin, and every wall triangle within a sphere's radius plus the skin, becomes a
// candidate; so does, within a candidate pair with a cluster, every pair of contact spheres closer than
// the skin (a cluster kernel then tests only those, not all 30 x 30 sub-sphere pairs of two CLS1 at every
// step: the contact spheres of a rotating body move by at most the bound needs_rebuild checks). The
// lists stay valid until some body (or moving wall) has moved more than half the skin, so most steps skip
// the grid entirely.
//
// Rebuild order is deterministic: pairs are emitted sorted by (a, b) whatever the thread count and sorted
// into one list per pair kind (pair_kind.hpp); the contact store carries the history of pairs that
// persist over by a merge on that order.
#pragma once

#include <cstdint>
#include <vector>

#include "polydem/parallel.hpp"
#include "polydem/scene.hpp"
#include "polydem/world.hpp"

namespace polydem {

struct WallTriangleRef {
  std::uint32_t wall;
  std::uint32_t triangle;
};

struct NeighbourLists {
  // Per body, the force slots of the pairs it takes part in (SlotLayout), in slot order.
  std::vector<std::uint32_t> pair_offset;
  std::vector<std::uint32_t> pair_refs;
  // Per body, the wall triangles within reach.
  std::vector<std::uint32_t> wall_offset;
  std::vector<WallTriangleRef> wall_refs;
  // Per pair of the contact store's cluster list, its sub-sphere pairs within reach (contact sphere ka of
  // a and kb of b closer than r_ka + r_kb + skin), as ka << 16 | kb, by increasing gap (below), equal
  // gaps by increasing key: cluster_element_pairs[cluster_offset[p] .. cluster_offset[p + 1]).
  std::vector<std::uint32_t> cluster_offset;
  std::vector<std::uint32_t> cluster_element_pairs;
  // The gap between the two contact spheres of each such pair at the rebuild (m, rounded down), and per
  // body a bound on how far any of its contact spheres has moved since (m, refreshed every step when
  // there are cluster pairs): a sub-sphere pair cannot touch while its gap exceeds the sum of its two
  // bodies' bounds, so in a bed most of the list is passed over without a distance test.
  std::vector<float> cluster_element_gap;
  std::vector<double> moved;
};

class BroadPhase {
 public:
  BroadPhase(const Scene& scene);
  // True when the lists may miss a contact: a body or a wall moved more than half the skin.
  bool needs_rebuild(const World& world) const;
  void rebuild(World& world, const std::vector<Wall>& walls, const std::vector<ShapeTemplate>& templates,
               const Parallelism& parallel);
  const NeighbourLists& lists() const { return lists_; }
  // Refreshes NeighbourLists::moved (after rebuild or not, every step before the narrow phases).
  void update_motion(const World& world, const Parallelism& parallel);
  // Forces a rebuild at the next step, e.g. after bodies were removed and the arrays compacted.
  void invalidate() { valid_ = false; }

 private:
  double turn_bound(const World& world, std::size_t i) const;
  // The phases of rebuild.
  void bin_bodies(const World& world);
  PairCandidates candidate_pairs(const World& world, const Parallelism& parallel);
  void file_pair_slots(const World& world);
  void find_wall_triangles(const World& world, const std::vector<Wall>& walls, const Parallelism& parallel);
  void find_cluster_element_pairs(const World& world, const std::vector<ShapeTemplate>& templates,
                                  const Parallelism& parallel);

  double skin_;
  double wall_prism_depth_;
  Vec3 domain_lo_, domain_hi_;
  bool valid_ = false;
  std::vector<Vec3> reference_position_;
  std::vector<Quat> reference_orientation_;
  std::vector<Vec3> reference_wall_offset_;
  NeighbourLists lists_;
  double cell_ = 0.0;  // m, grid cell size of the last rebuild
  int dims_[3] = {1, 1, 1};
  // Scratch kept between rebuilds to avoid reallocating.
  std::vector<std::uint32_t> cell_start_, cell_bodies_, body_cell_, counts_;
};

}  // namespace polydem
