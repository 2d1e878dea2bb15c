#include "polydem/solver.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

#include "polydem/body_pose.hpp"
#include "polydem/error.hpp"
#include "polydem/integrator.hpp"

namespace polydem {

Solver::Solver(Scene scene, int threads)
    : scene_(std::move(scene)), parallel_(threads), tables_(scene_), broad_phase_(scene_) {
  shortest_contact_ = check_time_step(scene_);

  World& w = world_;
  const bool polyhedra = std::any_of(scene_.templates.begin(), scene_.templates.end(),
                                     [](const ShapeTemplate& t) { return t.kind == ShapeKind::kPolyhedron; });
  if (polyhedra) wall_prisms_ = build_wall_prisms(scene_.walls, wall_prism_depth(scene_));
  for (const BodyInit& b : scene_.bodies) append_body(b);
  std::int64_t poured_ng = 0;
  for (const InsertionBatch& batch : scene_.insertions) {
    for (const BodyInit& b : batch.bodies)
      poured_ng += mass_to_ng(scene_.templates.at(b.template_index).mass);
  }
  if (ng_to_kg(w.initial_mass_ng + poured_ng) > kMaxLedgerMass)
    throw InputError(input_location(scene_.source, 0, "fill.mass") + ": more than " +
                     std::to_string(kMaxLedgerMass) + " kg of bodies; the mass ledger holds at most that");
  w.wall_offset.assign(scene_.walls.size(), Vec3::Zero());
  w.wall_velocity.assign(scene_.walls.size(), Vec3::Zero());
  assign_poses(w, scene_.templates);

  // Runaway bound: a body falling freely over the whole domain, plus what the scene puts in at t = 0
  // or through moving walls, with a factor 5 of margin.
  double height = 0.0, fastest = 0.0;
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const Wall& wall : scene_.walls) {
    for (const Vec3& v : wall.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
    if (!wall.motion.is_static())
      fastest = std::max(fastest,
                         wall.motion.displacement.norm() / (wall.motion.end_time - wall.motion.start_time));
  }
  auto extend = [&](const BodyInit& b) {
    lo = lo.cwiseMin(b.position), hi = hi.cwiseMax(b.position);
    fastest = std::max(fastest, b.velocity.norm());
  };
  for (const BodyInit& b : scene_.bodies) extend(b);
  for (const InsertionBatch& batch : scene_.insertions) {
    for (const BodyInit& b : batch.bodies) extend(b);
  }
  if (lo.allFinite()) height = (hi - lo).norm();
  max_speed_ = 5.0 * (std::sqrt(2.0 * scene_.gravity.norm() * height) + fastest) + 1.0;

  move_walls();
  pose_bodies(world_, scene_.templates, parallel_);
  evaluate_forces();
}

// Appends a body at the end of the arrays with the next id, so array order stays id order. The caller
// re-poses elements and invalidates the broad phase.
void Solver::append_body(const BodyInit& b) {
  World& w = world_;
  const ShapeTemplate& t = scene_.templates.at(b.template_index);
  BodyRecord r;
  r.id = w.next_id++;
  r.kind = t.kind;
  r.template_index = b.template_index;
  r.radius = t.bounding_radius;
  r.mass = t.mass;
  r.inv_mass = 1.0 / t.mass;
  r.inv_inertia = t.principal_inertia.cwiseInverse();
  r.rotates = t.rotation_free ? 0 : 1;
  r.position = b.position;
  r.orientation = b.orientation.normalized();
  r.velocity = b.velocity;
  r.angular_velocity = b.angular_velocity;
  // L = R I R^T w; only rotating bodies use it.
  const Mat3 rot = r.orientation.toRotationMatrix();
  r.angular_momentum = rot * t.principal_inertia.cwiseProduct(rot.transpose() * b.angular_velocity);
  w.append_body(r);
  w.contacts.add_bodies(1);
  w.initial_mass_ng += mass_to_ng(t.mass);
}

// The pour: the next batch enters once no live body reaches above its clear_below. It enters at the end
// of a step, at rest, and the forces are evaluated again so that positions, velocities and forces refer
// to the same time for the new bodies too (a few extra evaluations per run). That evaluation is at the
// time of the step's own, so it holds the tangential springs: advancing them would give every standing
// contact a second step's displacement. Every batch must be in before the gate starts to open, so one
// still waiting at that step is an error even when it could enter now: the bed record taken there
// (run.json's gate_opening) describes the whole fill. Half a step of slack, as the run driver's, absorbs
// the rounding of t = step dt.
void Solver::insert_due_bodies() {
  World& w = world_;
  if (w.next_insertion >= scene_.insertions.size()) return;
  const InsertionBatch& batch = scene_.insertions[w.next_insertion];
  double top = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < w.body_count(); ++i) top = std::max(top, w.position[i].z() + w.radius[i]);
  if (w.time >= scene_.insertion_deadline - 0.5 * scene_.time_step) {
    std::size_t waiting = 0;
    for (std::size_t k = w.next_insertion; k < scene_.insertions.size(); ++k)
      waiting += scene_.insertions[k].bodies.size();
    std::ostringstream msg;
    msg << "the fill is not complete at t = " << w.time << " s, when the gate starts to open: " << waiting
        << " bodies of the pour are still waiting, ";
    if (top >= batch.clear_below)
      msg << "because the bed reaches z = " << top << " m and the insertion region starts at "
          << batch.clear_below << " m";
    else
      msg << "the bed having settled below the insertion region (z = " << batch.clear_below << " m) only now";
    msg << "; lower fill.mass, raise hopper.height or fill.pour_height, or open the gate later";
    throw SimulationError(msg.str());
  }
  if (top >= batch.clear_below) return;
  for (const BodyInit& b : batch.bodies) append_body(b);
  ++w.next_insertion;
  assign_poses(w, scene_.templates);
  pose_bodies(w, scene_.templates, parallel_);
  broad_phase_.invalidate();
  evaluate_forces(false);
}

void Solver::step() {
  const double dt = scene_.time_step;
  {
    StageTimer t(profile_.kick_drift);
    kick_drift(world_, dt, parallel_);
    world_.time = static_cast<double>(world_.step + 1) * dt;
    ++world_.step;
  }
  {
    StageTimer t(profile_.walls);
    move_walls();
  }
  {
    StageTimer t(profile_.elements);
    pose_clusters(world_, scene_.templates, parallel_);
  }
  {
    StageTimer t(profile_.sink);
    remove_sunk_bodies();
  }
  evaluate_forces();
  Runaway runaway;
  {
    StageTimer t(profile_.kick);
    runaway = kick(world_, dt, max_speed_, parallel_);
  }
  if (runaway.found) {
    std::ostringstream msg;
    msg << "body " << world_.id[runaway.body] << " at t = " << world_.time << " s: ";
    if (std::isfinite(runaway.speed)) {
      msg << "speed " << runaway.speed << " m/s exceeds the bound " << max_speed_
          << " m/s derived from the scene";
    } else {
      msg << "state is not finite (NaN or infinity)";
    }
    msg << "; the integration is unstable: try time.dt = " << std::min(dt / 2.0, shortest_contact_ / 50.0)
        << " s";
    throw SimulationError(msg.str());
  }
  {
    StageTimer t(profile_.probe);
    book_discharged();
  }
  profile_.body_steps += static_cast<long long>(world_.body_count());
  if (scene_.sleep.enabled) {
    StageTimer t(profile_.sleep);
    profile_.asleep_body_steps += sleep_.update(world_, scene_.sleep, broad_phase_.lists(), dt).asleep;
  }
  insert_due_bodies();  // not timed as a stage: its force evaluation is timed by its own stages
}

void Solver::restore(World world, NeighbourBasis basis, const std::array<ContactWork, kPairKindCount>& work) {
  world_ = std::move(world);
  World& w = world_;
  // The rebuild reads positions, orientations, wall offsets and the poses made from them (the cluster
  // sub-sphere gaps): build at the basis, posed there, then put the current state back and pose it.
  auto swap_basis = [&] {
    w.position.swap(basis.position);
    w.orientation.swap(basis.orientation);
    w.wall_offset.swap(basis.wall_offset);
  };
  assign_poses(w, scene_.templates);
  swap_basis();
  pose_bodies(w, scene_.templates, parallel_);
  broad_phase_.rebuild(w, scene_.walls, scene_.templates, parallel_);
  swap_basis();
  pose_bodies(w, scene_.templates, parallel_);
  work_ = work;
}

void Solver::evaluate_forces(bool advance_springs) {
  update_neighbours();
  {
    // After the lists are current: only the polyhedra they hold are read by the kernels (body_pose.hpp).
    StageTimer t(profile_.elements);
    profile_.posed_polyhedron_steps +=
        static_cast<long long>(pose_polyhedra(world_, scene_.templates, broad_phase_.lists(), parallel_));
  }
  collide(advance_springs ? scene_.time_step : 0.0);
  gather_forces();
}

void Solver::move_walls() {
  for (std::size_t w = 0; w < scene_.walls.size(); ++w) {
    world_.wall_offset[w] = scene_.walls[w].motion.offset(world_.time);
    world_.wall_velocity[w] = scene_.walls[w].motion.velocity(world_.time);
  }
}

void Solver::remove_sunk_bodies() {
  const std::size_t n = world_.body_count();
  std::vector<std::uint8_t> keep;
  for (std::size_t i = 0; i < n; ++i) {
    if (world_.position[i].z() >= scene_.probe.sink_z) continue;
    if (keep.empty()) keep.assign(n, 1);
    keep[i] = 0;
  }
  if (keep.empty()) return;

  // Bodies reach the sink only through the orifice plane, so each is booked before it goes; book here
  // anyway so the ledger stays whole even for a body that jumped the plane within one step.
  std::vector<std::uint32_t> new_index(n);
  std::uint32_t next = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!keep[i] && !world_.discharged[i]) {
      world_.discharged[i] = 1;
      world_.discharged_mass_ng += mass_to_ng(world_.mass[i]);
      ++world_.discharged_count;
    }
    if (!keep[i]) ++world_.removed_count;
    new_index[i] = keep[i] ? next++ : 0;
  }
  World& w = world_;
  w.compact_bodies(keep);
  // Pairs with a removed body go; the rest keep their history under the new indices.
  w.contacts.remap(keep, new_index);
  assign_poses(w, scene_.templates);
  pose_bodies(w, scene_.templates, parallel_);
  broad_phase_.invalidate();
}

void Solver::update_neighbours() {
  StageTimer t(profile_.neighbours);
  if (broad_phase_.needs_rebuild(world_)) {
    broad_phase_.rebuild(world_, scene_.walls, scene_.templates, parallel_);
    ++profile_.neighbour_rebuilds;
  }
  broad_phase_.update_motion(world_, parallel_);
}

// Every pair kind in registry order (pair_kind.hpp), each kernel into its range of the force slots; the
// first contact too deep in a kind stops the run before the next kind runs.
void Solver::collide(double spring_dt) {
  World& w = world_;
  layout_ = w.contacts.slot_layout();
  contributions_.resize(layout_.slot_count());
  const StepContext ctx{scene_, tables_, broad_phase_.lists(), wall_prisms_, parallel_, spring_dt};
  for (const PairKindInfo& kind : pair_kinds()) {
    const int k = index_of(kind.kind);
    const bool walls = is_wall_kind(kind.kind);
    KernelOutput out{contributions_.data() + (walls ? layout_.wall_slot() : layout_.pair_slot(kind.kind)),
                     guards_[k], work_[k]};
    const ContactModel& model = walls ? scene_.particle_wall : scene_.particle_particle;
    {
      StageTimer t(profile_.*kind.profile);
      kind.collide[law_index(model.law)](w, ctx, out);
    }
    const std::uint64_t first = guards_[k].first();
    if (first != OverlapGuard::kNone)
      fail_overlap(walls ? first : w.contacts.first_body(kind.kind, first), kind.partner);
  }
}

void Solver::fail_overlap(std::size_t body, const char* what) const {
  std::ostringstream msg;
  msg << "body " << world_.id[body] << " at t = " << world_.time << " s overlaps " << what << " by more than "
      << kMaxOverlapFraction * 100.0 << " % of its radius; the contact is too soft for the load or the "
      << "time step too coarse: try time.dt = " << std::min(scene_.time_step / 2.0, shortest_contact_ / 50.0)
      << " s or a higher stiffness";
  throw SimulationError(msg.str());
}

void Solver::gather_forces() {
  StageTimer t(profile_.gather);
  const NeighbourLists& lists = broad_phase_.lists();
  const Vec3 g = scene_.gravity;
  const BodyContribution* contributions = contributions_.data();
  const BodyContribution* wall = contributions + layout_.wall_slot();
  const std::uint32_t* offsets = lists.pair_offset.data();
  const std::uint32_t* refs = lists.pair_refs.data();
  World& w = world_;
  parallel_.parallel_for(
      w.body_count(), 512, [&, contributions, wall, offsets, refs](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i) {
          // A sleeping body keeps the force it had when it fell asleep (sleep.hpp).
          if (w.asleep[i]) continue;
          double fx = wall[i].force.x(), fy = wall[i].force.y(), fz = wall[i].force.z();
          double tx = wall[i].torque.x(), ty = wall[i].torque.y(), tz = wall[i].torque.z();
          for (std::uint32_t k = offsets[i]; k < offsets[i + 1]; ++k) {
            const BodyContribution& c = contributions[refs[k]];
            fx += c.force.x(), fy += c.force.y(), fz += c.force.z();
            tx += c.torque.x(), ty += c.torque.y(), tz += c.torque.z();
          }
          w.contact_force[i] = Vec3(fx, fy, fz);
          w.force[i] = Vec3(fx + w.mass[i] * g.x(), fy + w.mass[i] * g.y(), fz + w.mass[i] * g.z());
          w.torque[i] = Vec3(tx, ty, tz);
        }
      });
}

void Solver::book_discharged() {
  const double floor_z = scene_.probe.floor_z;
  World& w = world_;
  for (std::size_t i = 0; i < w.body_count(); ++i) {
    if (w.discharged[i] || w.position[i].z() >= floor_z - w.radius[i]) continue;
    w.discharged[i] = 1;
    w.discharged_mass_ng += mass_to_ng(w.mass[i]);
    ++w.discharged_count;
  }
}

HopperMass Solver::hopper_mass() const {
  HopperMass m;
  for (std::size_t i = 0; i < world_.body_count(); ++i) {
    if (world_.discharged[i]) continue;
    m.in_hopper_ng += mass_to_ng(world_.mass[i]);
    ++m.bodies_in_hopper;
  }
  m.discharged_ng = world_.discharged_mass_ng;
  m.bodies_discharged = world_.discharged_count;
  return m;
}

std::uint64_t Solver::state_hash() const {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  auto mix = [&h](const void* data, std::size_t bytes) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t k = 0; k < bytes; ++k) h = (h ^ p[k]) * 0x100000001b3ULL;
  };
  mix(&world_.time, sizeof world_.time);
  mix(&world_.discharged_mass_ng, sizeof world_.discharged_mass_ng);
  for (std::size_t i = 0; i < world_.body_count(); ++i) {
    mix(&world_.id[i], sizeof(BodyId));
    mix(world_.position[i].data(), 3 * sizeof(double));
    mix(world_.orientation[i].coeffs().data(), 4 * sizeof(double));
    mix(world_.velocity[i].data(), 3 * sizeof(double));
    mix(world_.angular_velocity[i].data(), 3 * sizeof(double));
    if (scene_.sleep.enabled) {
      mix(&world_.asleep[i], sizeof(std::uint8_t));
      mix(&world_.slow_time[i], sizeof(double));
    }
  }
  return h;
}

double Solver::kinetic_energy() const {
  double e = 0.0;
  for (std::size_t i = 0; i < world_.body_count(); ++i) {
    e += 0.5 * world_.mass[i] * world_.velocity[i].squaredNorm();
    if (world_.rotates[i]) {
      e += 0.5 * world_.angular_velocity[i].dot(world_.angular_momentum[i]);
    } else {
      e += 0.5 / world_.inv_inertia[i].x() * world_.angular_velocity[i].squaredNorm();
    }
  }
  return e;
}

}  // namespace polydem
