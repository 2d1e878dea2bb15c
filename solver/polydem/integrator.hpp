// Velocity Verlet in kick-drift-kick form: after every step positions, velocities and forces all refer to
// the same time, which keeps energy checks and frames exact. Contact forces are evaluated once per step,
// between the drift and the second kick, with the half-step velocities (as LIGGGHTS does); a step in which
// a pour batch enters evaluates them again at its end, holding the tangential springs (solver.cpp).
//
// Rotation. Rotation-free bodies (spheres, single-sphere clusters) integrate the angular velocity
// directly and never update their orientation: nothing depends on it. Rigid bodies carry their angular
// momentum L (world frame): the torque kicks L, and the free rotation in between is the symmetric
// splitting of Dullweber, Leimkuhler & McLachlan, J. Chem. Phys. 107 (1997) 5840, into exact rotations
// about the principal axes (x/2, y/2, z, y/2, x/2). Each sub-rotation keeps |L| and the kinetic energy
// exactly, so torque-free tumbling conserves both to round-off and shows the intermediate-axis
// instability correctly.
#pragma once

#include "polydem/parallel.hpp"
#include "polydem/world.hpp"

namespace polydem {

// v += F/m dt/2, L += T dt/2, x += v dt, free rotation over dt. Both kicks pass over sleeping bodies.
void kick_drift(World& world, double dt, const Parallelism& parallel);

// A body that left the physics: NaN, or faster than the scene allows.
struct Runaway {
  bool found = false;
  std::size_t body = 0;  // array index, the smallest offending one
  double speed = 0.0;    // m/s (NaN for a non-finite state)
};

// v += F/m dt/2, L += T dt/2; reports the first body with a non-finite state or a speed above
// max_speed.
Runaway kick(World& world, double dt, double max_speed, const Parallelism& parallel);

// The torque-free rotation of one rigid body over dt (exposed for tests).
void rotate_free(Quat& orientation, const Vec3& angular_momentum, const Vec3& inv_inertia, double dt);

// World-frame angular velocity R I^-1 R^T L.
Vec3 angular_velocity_of(const Quat& orientation, const Vec3& angular_momentum, const Vec3& inv_inertia);

}  // namespace polydem
