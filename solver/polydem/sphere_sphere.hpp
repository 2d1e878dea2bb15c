// Narrow phase for sphere-sphere pairs (PairKind::kSphereSphere): the fast path, one contact point per
// pair and no indirection through sub-spheres.
#pragma once

#include "polydem/pair_kernel.hpp"

namespace polydem {

// Every candidate pair: the contact force where the spheres overlap, zero (and a reset spring) where they
// do not. Pairs deeper than the guard's fraction are reported by pair index.
LawKernels sphere_sphere_kernels();

}  // namespace polydem
