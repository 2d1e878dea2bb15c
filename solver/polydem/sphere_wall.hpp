// Narrow phase for contact spheres (spheres, and the sub-spheres of clusters) against wall triangles.
//
// A sphere resting on a flat floor split into triangles, or rolling over the shared edge of two of them,
// must feel one contact, not one per triangle. Three rules give that, in order:
//  1. per facet (coplanar connected triangles) only the nearest point counts;
//  2. an edge or vertex contact is dropped when a facet meeting at that edge or vertex has a face
//     contact with the same sphere (the sphere is over the flat or concave side: the face wins);
//  3. contacts with the same feature key (one edge seen from both its facets) count once.
// What remains are face contacts and contacts with convex edges and corners. Each contact's tangential
// spring is keyed by wall and feature, so it survives moving across the triangles of a facet.
#pragma once

#include "polydem/pair_kernel.hpp"

namespace polydem {

// PairKind::kSphereWall: writes each sphere or cluster body's total wall force and torque into its slot
// (polyhedra are left alone). A sphere body sums its touches; a cluster body takes, per wall, the mean
// (or sum, per particles.multi_contact) over its contact spheres' touches with that wall. Bodies deeper
// than the guard's fraction are reported by array index.
LawKernels sphere_wall_kernels();

}  // namespace polydem
