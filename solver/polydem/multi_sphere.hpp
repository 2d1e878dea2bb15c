// Narrow phase for body pairs where at least one body is a cluster (PairKind::kCluster: cluster-cluster,
// cluster-sphere).
//
// A cluster's contact parts are spheres (Hoehner et al. 2012, 2.2), so the pair is resolved sphere by
// sphere with the same contact function as two spheres, over the sub-sphere pairs the broad phase listed
// at the neighbour rebuild (pruned there against the other body's bounding sphere plus the skin), reading
// only those whose gap the bodies' motion since may have closed. The pair's force and moment on each master
// body are the mean over the pair's contact points (eqs. 3-4) or, as a scene option, their sum. Averaging is
// per body pair, never over all of a body's contacts. Each sub-sphere pair keeps its own tangential spring.
#pragma once

#include "polydem/pair_kernel.hpp"

namespace polydem {

// Pairs deeper than the guard's fraction are reported by pair index.
LawKernels cluster_pair_kernels();

}  // namespace polydem
