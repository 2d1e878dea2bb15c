// The only mutable state of a simulation. Body state is held one array per field, ordered by body id
// (array position = rank of the id among live bodies), so the hot loops stream through memory and the
// order of every reduction is fixed. Contact history lives in the contact store (contact_store.hpp),
// which keeps it across neighbour rebuilds and the compaction that removes discharged bodies.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "polydem/contact_store.hpp"
#include "polydem/scene.hpp"
#include "polydem/types.hpp"

namespace polydem {

inline constexpr std::uint32_t kNoElements = 0xffffffffu;

// One body's values, as the registry below moves them between the arrays and a record (insertion, and
// later checkpoints).
struct BodyRecord {
  BodyId id = 0;
  ShapeKind kind = ShapeKind::kSphere;
  int template_index = 0;
  double radius = 0.0;
  double mass = 0.0;
  double inv_mass = 0.0;
  Vec3 inv_inertia = Vec3::Zero();
  std::uint8_t rotates = 0;
  Vec3 position = Vec3::Zero();
  Quat orientation = Quat::Identity();
  Vec3 velocity = Vec3::Zero();
  Vec3 angular_velocity = Vec3::Zero();
  Vec3 angular_momentum = Vec3::Zero();
  Vec3 force = Vec3::Zero();
  Vec3 torque = Vec3::Zero();
  Vec3 contact_force = Vec3::Zero();
  std::uint8_t discharged = 0;
  double slow_time = 0.0;
  std::uint8_t asleep = 0;
};

struct World {
  double time = 0.0;  // s
  std::int64_t step = 0;

  // Per-body state, one array per field (for_each_body_array lists them all).
  std::vector<BodyId> id;
  std::vector<ShapeKind> kind;  // what the body is: decides its pair kinds (pair_kind.hpp)
  std::vector<int> template_index;
  std::vector<double> radius;            // m: bounding radius (the sphere radius for spheres)
  std::vector<double> mass;              // kg
  std::vector<double> inv_mass;          // 1/kg
  std::vector<Vec3> inv_inertia;         // 1/(kg m^2), principal, body frame
  std::vector<std::uint8_t> rotates;     // 0: rotation-free (spheres), the orientation is not integrated
  std::vector<Vec3> position;            // m, centre of mass
  std::vector<Quat> orientation;         // body to world
  std::vector<Vec3> velocity;            // m/s
  std::vector<Vec3> angular_velocity;    // rad/s, world frame
  std::vector<Vec3> angular_momentum;    // kg m^2/s, world frame; the state of rotating bodies
  std::vector<Vec3> force;               // N, total including gravity, at the current time
  std::vector<Vec3> torque;              // N m, about the centre of mass, world frame
  std::vector<Vec3> contact_force;       // N, contacts only (written to frames)
  std::vector<std::uint8_t> discharged;  // passed the orifice plane; booked in the ledger
  std::vector<double> slow_time;         // s the body has been slow with no fast neighbour (sleep.hpp)
  std::vector<std::uint8_t> asleep;      // 1: sleeping (world.sleep): not integrated, velocity zero

  // The registry of the per-body arrays: f(array, record field) for each, in a fixed order. Insertion,
  // compaction (and checkpoints) walk it, so a new field is one array, one record field and one line here.
  template <class F>
  void for_each_body_array(F&& f) {
    f(id, &BodyRecord::id), f(kind, &BodyRecord::kind), f(template_index, &BodyRecord::template_index);
    f(radius, &BodyRecord::radius), f(mass, &BodyRecord::mass), f(inv_mass, &BodyRecord::inv_mass);
    f(inv_inertia, &BodyRecord::inv_inertia), f(rotates, &BodyRecord::rotates);
    f(position, &BodyRecord::position), f(orientation, &BodyRecord::orientation);
    f(velocity, &BodyRecord::velocity), f(angular_velocity, &BodyRecord::angular_velocity);
    f(angular_momentum, &BodyRecord::angular_momentum), f(force, &BodyRecord::force);
    f(torque, &BodyRecord::torque), f(contact_force, &BodyRecord::contact_force);
    f(discharged, &BodyRecord::discharged), f(slow_time, &BodyRecord::slow_time);
    f(asleep, &BodyRecord::asleep);
  }
  // Appends a body at the end of every array.
  void append_body(const BodyRecord& b) {
    for_each_body_array([&](auto& array, auto field) { array.push_back(b.*field); });
  }
  // Keeps the bodies whose keep flag is set, in order, in every array.
  void compact_bodies(const std::vector<std::uint8_t>& keep) {
    for_each_body_array([&](auto& array, auto) {
      std::size_t out = 0;
      for (std::size_t i = 0; i < array.size(); ++i) {
        if (keep[i]) array[out++] = array[i];
      }
      array.resize(out);
    });
  }

  // World positions of the contact spheres of cluster bodies, refreshed after every drift:
  // element_begin[i] indexes element_position for a cluster body, kNoElements for others.
  std::vector<std::uint32_t> element_begin;
  std::vector<Vec3> element_position;
  // World positions of the vertices of polyhedron bodies (kNoElements for other bodies), refreshed only
  // for the bodies in a candidate pair or with a wall triangle in reach (body_pose.hpp): vertex_stale[i]
  // is 1 while body i's are older than its pose. Read a body's vertices with current_vertices().
  std::vector<std::uint32_t> vertex_begin;
  std::vector<Vec3> vertex_position;
  std::vector<std::uint8_t> vertex_stale;

  ContactStore contacts;

  // Wall poses.
  std::vector<Vec3> wall_offset;    // m
  std::vector<Vec3> wall_velocity;  // m/s

  // Mass ledger in integer picograms (1e-15 kg) so in-hopper + discharged = initial holds exactly;
  // int64 holds up to kMaxLedgerMass.
  std::int64_t initial_mass_ng = 0;
  std::int64_t discharged_mass_ng = 0;
  std::int64_t discharged_count = 0;
  std::int64_t removed_count = 0;  // discharged bodies that have left through the sink

  // The pour (Scene::insertions): the next batch to enter, and the id its first body gets.
  std::size_t next_insertion = 0;
  BodyId next_id = 0;

  std::size_t body_count() const { return id.size(); }
};

inline constexpr double kMaxLedgerMass = 9000.0;  // kg
inline std::int64_t mass_to_ng(double kg) {
  return static_cast<std::int64_t>(kg * 1e15 + 0.5);
}
inline double ng_to_kg(std::int64_t ng) {
  return static_cast<double>(ng) * 1e-15;
}

}  // namespace polydem
