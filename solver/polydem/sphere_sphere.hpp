// Narrow phase for sphere-sphere pairs. Clusters will reuse it through their sub-spheres.
#pragma once

#include <vector>

#include "polydem/contact_table.hpp"
#include "polydem/overlap_guard.hpp"
#include "polydem/parallel.hpp"
#include "polydem/world.hpp"

namespace polydem {

// What one pair contributes to its two bodies; written by the pair's own task, summed per body later.
struct PairContribution {
  Vec3 force_on_a;   // N; body b receives the opposite
  Vec3 torque_on_a;  // N m
  Vec3 torque_on_b;  // N m
};

// Evaluates every candidate pair: the contact force where the spheres overlap, zero (and a reset
// spring) where they do not. Pairs deeper than the guard's fraction are reported by pair index.
void collide_sphere_sphere(World& world, const ContactTable& table, double dt, const Parallelism& parallel,
                           std::vector<PairContribution>& out, OverlapGuard& guard);

}  // namespace polydem
