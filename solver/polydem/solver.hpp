// The engine: owns the World and runs the stages of a step in a fixed order. Observers (frames, the mass
// record, progress) are the run driver's business; the solver only keeps the state and its ledger.
#pragma once

#include <cstdint>
#include <vector>

#include "polydem/broad_phase.hpp"
#include "polydem/contact_table.hpp"
#include "polydem/overlap_guard.hpp"
#include "polydem/parallel.hpp"
#include "polydem/polyhedron_pair.hpp"
#include "polydem/polyhedron_wall.hpp"
#include "polydem/profile.hpp"
#include "polydem/scene.hpp"
#include "polydem/sphere_sphere.hpp"
#include "polydem/world.hpp"

namespace polydem {

// Contacts deeper than this fraction of the smaller radius stop the run.
inline constexpr double kMaxOverlapFraction = 0.25;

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
  const PolyhedronWork& polyhedron_pair_work() const { return polyhedron_pair_work_; }
  const PolyhedronWork& polyhedron_wall_work() const { return polyhedron_wall_work_; }
  int threads() const { return parallel_.threads(); }
  double shortest_contact_time() const { return shortest_contact_; }
  double speed_bound() const { return max_speed_; }

  // Mass of the bodies not yet discharged, summed independently of the discharge ledger.
  HopperMass hopper_mass() const;
  // FNV-1a over the full dynamic state, in id order; equal hashes mean bitwise-equal states.
  std::uint64_t state_hash() const;
  // Kinetic energy (translation and rotation), J.
  double kinetic_energy() const;

 private:
  void append_body(const BodyInit& b);
  void insert_due_bodies();
  void move_walls();
  void remove_sunk_bodies();
  void update_neighbours();
  void collide();
  void gather_forces();
  void book_discharged();
  void evaluate_forces();
  [[noreturn]] void fail_overlap(std::size_t body, const char* what) const;

  Scene scene_;
  Parallelism parallel_;
  ContactTable table_;
  BroadPhase broad_phase_;
  World world_;
  StageProfile profile_;
  double shortest_contact_ = 0.0;
  double max_speed_ = 0.0;
  bool polyhedra_ = false;  // the scene has polyhedron templates: bodies carry wall planes
  WallPrisms wall_prisms_;
  PolyhedronWork polyhedron_pair_work_, polyhedron_wall_work_;
  std::vector<BodyContribution> pair_contributions_;
  std::vector<Vec3> wall_force_, wall_torque_;
  OverlapGuard pair_guard_{kMaxOverlapFraction};
  OverlapGuard wall_guard_{kMaxOverlapFraction};
  OverlapGuard multi_guard_{kMaxOverlapFraction};
  OverlapGuard polyhedron_guard_{kMaxOverlapFraction};
  OverlapGuard sphere_polyhedron_guard_{kMaxOverlapFraction};
  OverlapGuard polyhedron_wall_guard_{kMaxOverlapFraction};
};

}  // namespace polydem
