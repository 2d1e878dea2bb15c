// Broad phase: a uniform cell grid turned into Verlet lists. Every pair of bodies whose bounding spheres
// are closer than the skin, and every wall triangle within a sphere's radius plus the skin, becomes a
// candidate. The lists stay valid until some body (or moving wall) has moved more than half the skin,
// so most steps skip the grid entirely.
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
};

class BroadPhase {
 public:
  BroadPhase(const Scene& scene);
  // True when the lists may miss a contact: a body or a wall moved more than half the skin.
  bool needs_rebuild(const World& world) const;
  void rebuild(World& world, const std::vector<Wall>& walls, const Parallelism& parallel);
  const NeighbourLists& lists() const { return lists_; }
  // Forces a rebuild at the next step, e.g. after bodies were removed and the arrays compacted.
  void invalidate() { valid_ = false; }

 private:
  // The phases of rebuild.
  void bin_bodies(const World& world);
  PairCandidates candidate_pairs(const World& world, const Parallelism& parallel);
  void file_pair_slots(const World& world);
  void find_wall_triangles(const World& world, const std::vector<Wall>& walls, const Parallelism& parallel);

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
