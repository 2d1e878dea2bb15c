// The pose stages: where the contact parts of every body are in world space at the current time. A
// cluster's contact spheres (Hoehner et al. 2012, eqs. 1-2) and a polyhedron's vertices are computed once
// per step for every body, after the drift, so each pair kernel reads them instead of rotating a
// template per pair. Spheres need nothing: their centre is their position.
//
// The offsets (element_begin, vertex_begin) follow the body arrays and are rebuilt whenever bodies come
// or go (assign_poses); the positions are refreshed by pose_bodies.
#pragma once

#include <vector>

#include "polydem/common_plane.hpp"
#include "polydem/parallel.hpp"
#include "polydem/scene.hpp"
#include "polydem/world.hpp"

namespace polydem {

// Lays out element_position and vertex_position for the live bodies (in body order) and sizes them.
void assign_poses(World& world, const std::vector<ShapeTemplate>& templates);

// World positions of every cluster body's contact spheres and every polyhedron body's vertices.
// moved_only: pass over sleeping bodies, whose poses are those of the last call (not after assign_poses).
void pose_bodies(World& world, const std::vector<ShapeTemplate>& templates, const Parallelism& parallel,
                 bool moved_only = false);

// The world-space view of polyhedron body i (its vertices must have been posed).
PolyhedronView polyhedron_view(const World& world, const ShapeTemplate& shape, std::size_t i);

}  // namespace polydem
