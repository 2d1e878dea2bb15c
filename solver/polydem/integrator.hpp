// Velocity Verlet in kick-drift-kick form: after every step positions, velocities and forces all refer to
// the same time, which keeps energy checks and frames exact. Contact forces are evaluated once per step,
// between the drift and the second kick, with the half-step velocities (as LIGGGHTS does).
// Spheres have isotropic inertia, so their rotation needs no orientation update: the angular velocity
// alone determines every contact velocity.
#pragma once

#include "polydem/parallel.hpp"
#include "polydem/world.hpp"

namespace polydem {

// v += F/m dt/2, w += T/I dt/2, x += v dt.
void kick_drift(World& world, double dt, const Parallelism& parallel);

// A body that left the physics: NaN, or faster than the scene allows.
struct Runaway {
  bool found = false;
  std::size_t body = 0;  // array index, the smallest offending one
  double speed = 0.0;    // m/s (NaN for a non-finite state)
};

// v += F/m dt/2, w += T/I dt/2; reports the first body with a non-finite state or a speed above
// max_speed.
Runaway kick(World& world, double dt, double max_speed, const Parallelism& parallel);

}  // namespace polydem
