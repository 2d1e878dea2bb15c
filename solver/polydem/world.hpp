// The only mutable state of a simulation. Body state is held one array per field, ordered by body id
// (array position = rank of the id among live bodies), so the hot loops stream through memory and the
// order of every reduction is fixed. Contact history is keyed by body ids and wall features, so it
// survives neighbour rebuilds and the compaction that removes discharged bodies.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "polydem/common_plane.hpp"
#include "polydem/scene.hpp"
#include "polydem/types.hpp"

namespace polydem {

// Sphere-sphere candidate pairs from the last neighbour rebuild, sorted by (id_a, id_b), with the
// tangential spring of each pair. A pair whose spheres do not touch has a zero spring.
struct SpherePairs {
  std::vector<std::uint32_t> a, b;  // array indices, a < b
  std::vector<Vec3> spring;         // m, Cundall-Strack tangential displacement
  std::size_t size() const { return a.size(); }
};

// Body pairs where at least one body is a cluster: the contact is between their contact spheres, with
// a tangential spring per sub-sphere pair (Hoehner et al. 2012, 2.2).
struct SubSpring {                   // trivially constructible, see WallSpring
  std::uint16_t sphere_a, sphere_b;  // contact-sphere indices in each template
  Vec3 spring;
};
// The sub-sphere springs of one body pair. Clusters of many overlapping sub-spheres (CLS1) can touch at
// dozens of sub-sphere pairs, so the list is a vector; it only grows, so the hot loop rarely allocates.
struct SubSprings {
  std::vector<SubSpring> items;
  int count() const { return static_cast<int>(items.size()); }
};
struct MultiSpherePairs {
  std::vector<std::uint32_t> a, b;  // array indices, a < b
  std::vector<SubSprings> springs;
  std::size_t size() const { return a.size(); }
};

inline constexpr std::uint32_t kNoElements = 0xffffffffu;

// A tangential spring of one polyhedron contact point, keyed by the features that make the point
// (patch_force.hpp), so it follows the point from step to step.
struct PointSpring {  // trivially constructible, see WallSpring
  std::uint64_t key;
  Vec3 spring;  // m
};

// The history of a polyhedron pair (Hoehner et al. 2012, 3): the last common plane, which warm-starts
// the next search, and the tangential springs of its contact points.
struct PlaneHistory {
  CommonPlaneWarmStart warm;  // normal (a -> b), gap and FCP's cached features
  std::uint8_t valid = 0;     // 0: no plane yet (the bounding spheres were apart), start cold
};
struct PolyhedronHistory {
  PlaneHistory plane;
  std::vector<PointSpring> springs;
};
struct PolyhedronPairs {
  std::vector<std::uint32_t> a, b;  // array indices, a < b
  std::vector<PolyhedronHistory> history;
  std::size_t size() const { return a.size(); }
};

// Per body, the planes of its contacts with wall prisms (polyhedron_wall.hpp), keyed by wall triangle,
// to warm-start the search. The tangential springs are per contact point, in wall_point_springs.
struct WallPlane {
  std::uint64_t key;          // wall << 32 | triangle
  CommonPlaneWarmStart warm;  // normal from the body to the wall
};
inline constexpr int kMaxWallPlanes = 32;
struct WallPlanes {
  int count = 0;
  std::array<WallPlane, kMaxWallPlanes> items;
};

// One sphere-wall contact's history. The key names the wall feature (see sphere_wall.hpp) so a sphere
// sliding across the triangles of one flat facet keeps its spring.
// Trivially constructible on purpose: the fixed-size arrays below are created per body per step, and
// default member initialisers would make that a kilobyte of stores.
struct WallSpring {
  std::uint64_t key;
  Vec3 spring;
};

inline constexpr int kMaxWallContacts = 16;

struct WallSprings {
  int count = 0;
  std::array<WallSpring, kMaxWallContacts> items;
};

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
    f(discharged, &BodyRecord::discharged);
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
  // World positions of the vertices of polyhedron bodies, likewise (kNoElements for other bodies).
  std::vector<std::uint32_t> vertex_begin;
  std::vector<Vec3> vertex_position;

  // Contact store.
  SpherePairs sphere_pairs;
  MultiSpherePairs multi_pairs;
  PolyhedronPairs polyhedron_pairs;
  // A sphere or cluster with a polyhedron: a spring per contact sphere (SubSpring::sphere_b = 0).
  MultiSpherePairs sphere_polyhedron_pairs;
  std::vector<WallSprings> wall_springs;  // per body
  std::vector<WallPlanes> wall_planes;    // per body when the scene has polyhedra, else empty
  std::vector<std::vector<PointSpring>> wall_point_springs;  // likewise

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
