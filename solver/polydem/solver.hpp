// The engine: owns the World and runs the stages of a step in a fixed order. Observers (frames, the mass
// record, progress) are the run driver's business; the solver only keeps the state and its ledger.
#pragma once

#include <cstdint>
#include <vector>

#include "polydem/broad_phase.hpp"
#include "polydem/contact_table.hpp"
#include "polydem/overlap_guard.hpp"
#include "polydem/pair_kernel.hpp"
#include "polydem/parallel.hpp"
#include "polydem/profile.hpp"
#include "polydem/scene.hpp"
#include "polydem/sleep.hpp"
#include "polydem/wall_prism.hpp"
#include "polydem/world.hpp"

namespace polydem {

struct HopperMass {
  std::int64_t in_hopper_ng = 0;
  std::int64_t discharged_ng = 0;
  std::int64_t bodies_in_hopper = 0;
  std::int64_t bodies_discharged = 0;
};

class Solver {
 public:
  // Validates the time step (InputError) and evaluates the forces of the initial state.
  Solver(Scene scene, int threads);

  void step();

  const Scene& scene() const { return scene_; }
  const World& world() const { return world_; }
  World& world() { return world_; }
  const StageProfile& profile() const { return profile_; }
  StageProfile& profile() { return profile_; }
  // Common-plane queries, touching contacts and contact points so far: polyhedron pairs, and polyhedron
  // contacts with wall triangles (queries per triangle, contacts per facet group).
  const ContactWork& polyhedron_pair_work() const { return work_[index_of(PairKind::kPolyhedronPair)]; }
  const ContactWork& polyhedron_wall_work() const { return work_[index_of(PairKind::kPolyhedronWall)]; }
  const ContactWork& work(PairKind kind) const { return work_[index_of(kind)]; }
  // The candidates of the current step (broad_phase.hpp), for the indices of world().
  const NeighbourLists& neighbour_lists() const { return broad_phase_.lists(); }
  int threads() const { return parallel_.threads(); }
  double shortest_contact_time() const { return shortest_contact_; }
  double speed_bound() const { return max_speed_; }

  // Mass of the bodies not yet discharged, summed independently of the discharge ledger.
  HopperMass hopper_mass() const;
  // FNV-1a over the full dynamic state, in id order; equal hashes mean bitwise-equal states. With
  // world.sleep on, the sleep state (flags and clocks) is part of it.
  std::uint64_t state_hash() const;
  // Kinetic energy (translation and rotation), J.
  double kinetic_energy() const;

  // Where the neighbour lists were last built: the body positions and orientations and the wall offsets
  // the last rebuild saw. They are world().position, orientation and wall_offset at the end of any step
  // in which profile().neighbour_rebuilds grew: nothing moves a body or a wall after the rebuild of a
  // step, and every change of the body set forces one in the same step.
  struct NeighbourBasis {
    std::vector<Vec3> position;
    std::vector<Quat> orientation;
    std::vector<Vec3> wall_offset;
  };
  // Resume (checkpoint.hpp): the world becomes `world` (a state of this scene at the end of a step), the
  // neighbour lists are rebuilt at `basis` as the saved run last built them (the same candidates, so
  // the contact store keeps every history), the poses are refreshed and the work counters continue from
  // `work`. The next step() is then bitwise the step the saved run took next.
  void restore(World world, NeighbourBasis basis, const std::array<ContactWork, kPairKindCount>& work);
  const std::array<ContactWork, kPairKindCount>& work_counters() const { return work_; }

 private:
  void append_body(const BodyInit& b);
  void insert_due_bodies();
  void move_walls();
  void remove_sunk_bodies();
  void update_neighbours();
  void collide(double spring_dt);
  void gather_forces();
  void book_discharged();
  // advance_springs = false evaluates the forces again at the time of the last evaluation: the contact
  // law adds no tangential displacement (its dt is 0), so the springs stay as that evaluation left them.
  void evaluate_forces(bool advance_springs = true);
  [[noreturn]] void fail_overlap(std::size_t body, const char* what) const;

  Scene scene_;
  Parallelism parallel_;
  ContactTables tables_;
  BroadPhase broad_phase_;
  World world_;
  StageProfile profile_;
  double shortest_contact_ = 0.0;
  double max_speed_ = 0.0;
  WallPrisms wall_prisms_;  // built when the scene has polyhedra
  SlotLayout layout_;       // of the contact store at the last collide
  std::vector<BodyContribution> contributions_;
  std::array<OverlapGuard, kPairKindCount> guards_;
  std::array<ContactWork, kPairKindCount> work_;
  SleepTracker sleep_;
};

}  // namespace polydem
