// Narrow phase for body pairs where at least one body is a cluster (cluster-cluster, cluster-sphere).
//
// A cluster's contact parts are spheres (Hoehner et al. 2012, 2.2), so the pair is resolved sphere by
// sphere with the same contact function as two spheres, after pruning each contact sphere against the
// other body's bounding sphere. The pair's force and moment on each master body are the mean over the
// pair's contact points (eqs. 3-4) or, as a scene option, their sum. Averaging is per body pair, never
// over all of a body's contacts. Each sub-sphere pair keeps its own tangential spring.
#pragma once

#include <vector>

#include "polydem/contact_table.hpp"
#include "polydem/overlap_guard.hpp"
#include "polydem/parallel.hpp"
#include "polydem/scene.hpp"
#include "polydem/sphere_sphere.hpp"
#include "polydem/world.hpp"

namespace polydem {

// Writes slots out[2p] (body a) and out[2p + 1] (body b) for every pair p of world.multi_pairs. Pairs
// deeper than the guard's fraction are reported by pair index.
void collide_multi_sphere(World& world, const std::vector<ShapeTemplate>& templates,
                          const ContactTable& table, MultiContact mode, double dt,
                          const Parallelism& parallel, BodyContribution* out, OverlapGuard& guard);

}  // namespace polydem
