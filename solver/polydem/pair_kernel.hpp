// The one kernel signature every pair kind is registered behind (pair_kind.hpp), and the registry.
//
// A kernel resolves all contacts of its kind in one call: it reads the world and the step's context,
// writes one force slot per contact side (its range of the SlotLayout), updates the contacts' history in
// the contact store, and reports the first contact that is too deep. It is instantiated for every
// contact law (contact_laws.hpp); the solver picks the instantiation for the law of the kind's contact
// model (particle-particle or particle-wall) once per step. As in Box2D (b2StepContext, the [shape][shape]
// function table of contact.c) and Jolt (CollisionDispatch), adding a pair kind is a kernel file, its cells
// in the shape table, a row in the registry, for a body pair a pair list in the contact store, and a new
// checkpoint format (a checkpoint holds a work counter per kind) (solver/DESIGN.md, "Extending the
// pipeline").
#pragma once

#include <array>
#include <cstdint>

#include "polydem/broad_phase.hpp"
#include "polydem/contact_laws.hpp"
#include "polydem/contact_table.hpp"
#include "polydem/overlap_guard.hpp"
#include "polydem/pair_kind.hpp"
#include "polydem/parallel.hpp"
#include "polydem/profile.hpp"
#include "polydem/scene.hpp"
#include "polydem/wall_prism.hpp"
#include "polydem/world.hpp"

namespace polydem {

// What a contact contributes to one of its bodies: written by the contact's own task, summed per body
// later in slot order (the gather), so the sum does not depend on the thread count.
struct BodyContribution {
  Vec3 force;   // N
  Vec3 torque;  // N m, about the body's centre of mass
};

// Work counters of a kernel, summed over a run (for the profile and the benchmarks); the polyhedron
// kernels and the cluster kernel fill them.
struct ContactWork {
  std::int64_t candidates = 0;      // pairs (body-triangle pairs) tested past the bounding spheres
  std::int64_t plane_queries = 0;   // common-plane searches (the rest were apart along the last plane);
                                    // for clusters, the sub-sphere pairs tested
  std::int64_t touching = 0;        // of which found an overlap
  std::int64_t contact_points = 0;  // points over the touching pairs
};
using PolyhedronWork = ContactWork;  // the name the run summaries use

// Everything a kernel reads besides the world, for this step.
struct StepContext {
  const Scene& scene;  // templates, walls, multi_contact, polyhedron settings
  const ContactTables& tables;
  const NeighbourLists& lists;  // wall triangles within reach of each body
  const WallPrisms& prisms;     // the wall triangles as prisms, for polyhedra
  const Parallelism& parallel;
  double dt;  // s, the contact law's step for the tangential springs (0: hold them)
};

// What a kernel writes besides the contact store.
struct KernelOutput {
  // Body-pair kinds: pair p writes slots[2p] (body a) and slots[2p + 1] (body b). Wall kinds: body i
  // writes slots[i], for every body of the kind's shapes.
  BodyContribution* slots;
  OverlapGuard& guard;  // reports the pair (body-pair kinds) or the body (wall kinds) too deep
  ContactWork& work;
};

using CollideFn = void (*)(World&, const StepContext&, KernelOutput&);
// One kernel per contact law, at the law's position in ContactLaws.
using LawKernels = std::array<CollideFn, kContactLawCount>;

// LawKernels of a kernel type K with `template <class Law> static void collide(World&, const
// StepContext&, KernelOutput&)`.
template <class K, std::size_t... I>
LawKernels law_kernels(std::index_sequence<I...>) {
  return {&K::template collide<std::tuple_element_t<I, ContactLaws>>...};
}
template <class K>
LawKernels law_kernels() {
  return law_kernels<K>(std::make_index_sequence<kContactLawCount>{});
}

struct PairKindInfo {
  PairKind kind;
  double StageProfile::*profile;  // the stage its time goes to
  const char* partner;            // "another sphere", "a wall": what a body too deep overlaps
  LawKernels collide;
};

// The registry, indexed by PairKind.
const std::array<PairKindInfo, kPairKindCount>& pair_kinds();

}  // namespace polydem
