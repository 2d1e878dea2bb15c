// Inscribing N spheres into a closed convex mesh: the generator of the committed multi-sphere templates
// (meshes/cls1-3.clu, Hoehner et al. 2012, 2.2 and 4: CLS1/2/3 = 30/20/10 sub-spheres approximating
// PS1, PS2 and the cube). A tool, not part of the engine: polydem-make-clusters runs it, the solver only
// reads its .clu output (polydem/cluster_shape.hpp).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "polydem/cluster_shape.hpp"
#include "polydem/types.hpp"

namespace polydem {

// Generator settings for inscribing spheres into a closed convex mesh.
struct SphereFitSettings {
  int sphere_count = 0;
  int grid_cells = 96;       // sample cells along the longest side of the mesh's bounding box
  int candidate_stride = 2;  // candidate centres on a lattice of this many sample spacings
  double min_radius = 0.0;   // m; candidate spheres smaller than this are not used
};

struct SphereFit {
  std::vector<SubSphere> spheres;  // in the mesh frame, in the order they were placed
  double polyhedron_volume = 0.0;  // m^3, exact (divergence theorem)
  double sample_spacing = 0.0;     // m
};

// Greedy maximum-coverage fit (see sphere_fit.cpp for the algorithm). Deterministic. Throws InputError
// naming `label` if the mesh is not closed, convex and outward-wound, or if fewer than
// settings.sphere_count spheres can each add uncovered volume.
SphereFit fit_spheres_in_convex_mesh(const std::vector<Vec3>& vertices,
                                     const std::vector<std::array<int, 3>>& triangles,
                                     const SphereFitSettings& settings, const std::string& label);

}  // namespace polydem
