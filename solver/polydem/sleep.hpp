// Resting bodies sleep (world.sleep = on): a body whose speed has stayed below world.sleep_speed for
// world.sleep_time, with no fast body or moving wall in reach, is frozen. It is not integrated, its
// velocity is zero, and its contacts with other sleeping bodies and with the (then static) walls are not
// evaluated; their springs stay as they were. Its contacts with awake bodies are evaluated as usual, so
// to an awake body a sleeping one is an immovable obstacle, as a wall is.
//
// Why not whole islands, as Box2D v3 (solver_set.c, island.c) and Jolt (IslandBuilder) put to sleep: a
// hopper's bed is one connected island while it discharges, so an island rule would let nothing sleep
// before the flow has stopped, yet the dead zones in the corners of a flat-bottom hopper stay still for
// the whole run. So here a body falls asleep on its own, and what islands do for waking is done by
// proximity instead:
//   - a sleeping body wakes when a candidate partner of the neighbour lists (within the Verlet skin) is
//     awake and fast, or when a moving wall (the opening gate) has a triangle in its reach;
//   - a body that wakes wakes the sleeping bodies it touches (bounding spheres overlapping), one ring per
//     step, so a push spreads at least one body per step, far faster than any physical wave in the bed;
//   - an awake body whose partner is fast restarts its clock, so the slow bodies next to a flowing region
//     stay awake as a buffer, and a body never falls asleep only to be woken at the next step.
// A woken body starts from rest with the force it had when it fell asleep (its net force was then close
// to zero: it had been at rest for sleep_time), and its contacts are evaluated again from the next force
// evaluation on.
//
// Determinism: the update is one serial pass over the bodies and the pair lists after the second kick,
// reading only the state of the step, so the result does not depend on the thread count. The mass ledger
// does not change: a sleeping body is booked or removed like any other.
#pragma once

#include <cstdint>
#include <vector>

#include "polydem/broad_phase.hpp"
#include "polydem/scene.hpp"
#include "polydem/world.hpp"

namespace polydem {

// What one sleep update did (and how many bodies sleep after it).
struct SleepUpdate {
  std::int64_t asleep = 0;  // bodies asleep after the update
  std::int64_t woken = 0;   // bodies woken by it
  std::int64_t fell = 0;    // bodies that fell asleep in it
};

class SleepTracker {
 public:
  // The sleep update at the end of a step of dt (s), after the second kick.
  SleepUpdate update(World& world, const SleepSettings& settings, const NeighbourLists& lists, double dt);

 private:
  // Scratch kept between steps.
  std::vector<std::uint8_t> fast_, disturbed_, woken_;
};

}  // namespace polydem
