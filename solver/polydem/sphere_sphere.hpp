// Narrow phase for sphere-sphere pairs. Clusters will reuse it through their sub-spheres.
#pragma once

#include <vector>

#include "polydem/contact_table.hpp"
#include "polydem/overlap_guard.hpp"
#include "polydem/parallel.hpp"
#include "polydem/world.hpp"

namespace polydem {

// What a contact contributes to one of its bodies: written by the contact's own task, summed per body
// later. A pair p owns slots 2p (body a) and 2p + 1 (body b), so the gather is a plain sum.
struct BodyContribution {
  Vec3 force;   // N
  Vec3 torque;  // N m, about the body's centre of mass
};

// Evaluates every candidate pair: the contact force where the spheres overlap, zero (and a reset
// spring) where they do not. Pairs deeper than the guard's fraction are reported by pair index.
void collide_sphere_sphere(World& world, const ContactTable& table, double dt, const Parallelism& parallel,
                           std::vector<BodyContribution>& out, OverlapGuard& guard);

}  // namespace polydem
