// The pose stages: where the contact parts of the bodies are in world space at the current time. A
// cluster's contact spheres (Hoehner et al. 2012, eqs. 1-2) and a polyhedron's vertices are computed once
// per step, after the drift, so each pair kernel reads them instead of rotating a template per pair.
// Spheres need nothing: their centre is their position.
//
// Contact spheres are posed for every awake cluster (the neighbour rebuild reads them). Vertices are posed
// only for the polyhedra that a kernel will read this step: those in a candidate pair or with a wall triangle
// in reach in the current neighbour lists (pose_polyhedra, after the lists are brought up to date). A
// body in free fall, or discharged below the hopper but not yet sunk, costs no pose; its cached vertices
// go stale and are posed again when it next has a candidate. The values are the same whichever bodies
// are posed, so this changes no result. Anything else that wants a body's vertices (frames, tests) reads
// them with current_vertices(), which poses a stale body on the fly.
//
// The offsets (element_begin, vertex_begin) follow the body arrays and are rebuilt whenever bodies come
// or go (assign_poses); the positions are refreshed by the pose functions.
#pragma once

#include <span>
#include <vector>

#include "polydem/broad_phase.hpp"
#include "polydem/common_plane.hpp"
#include "polydem/parallel.hpp"
#include "polydem/scene.hpp"
#include "polydem/world.hpp"

namespace polydem {

// Lays out element_position and vertex_position for the live bodies (in body order) and sizes them.
void assign_poses(World& world, const std::vector<ShapeTemplate>& templates);

// World positions of every cluster body's contact spheres and every polyhedron body's vertices (after
// assign_poses, a restore, or anything else that changes the body arrays).
void pose_bodies(World& world, const std::vector<ShapeTemplate>& templates, const Parallelism& parallel);

// The step's pose of the clusters' contact spheres, passing over sleeping bodies (their poses are those
// of an earlier call: they have not moved since).
void pose_clusters(World& world, const std::vector<ShapeTemplate>& templates, const Parallelism& parallel);

// The step's pose of the polyhedra's vertices: only bodies with a candidate in `lists`, which must be
// those of the current body arrays; a sleeping body only if its vertices are stale. Returns the number
// of bodies posed.
std::size_t pose_polyhedra(World& world, const std::vector<ShapeTemplate>& templates,
                           const NeighbourLists& lists, const Parallelism& parallel);

// The world-space view of polyhedron body i, on the cached vertices (they must be current: the kernels
// read only bodies that pose_polyhedra posed).
PolyhedronView polyhedron_view(const World& world, const ShapeTemplate& shape, std::size_t i);

// Polyhedron body i's world vertices at the current time: the cache when it is current, else computed
// into `scratch` (the same values the pose would give).
std::span<const Vec3> current_vertices(const World& world, const ShapeTemplate& shape, std::size_t i,
                                       std::vector<Vec3>& scratch);

}  // namespace polydem
