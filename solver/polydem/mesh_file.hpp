// Reading triangle meshes (STL, OBJ) through VTK's readers, for walls and polyhedron templates alike.
// Polygons with more than three corners are split into a fan of triangles.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "polydem/types.hpp"

namespace polydem {

struct TriangleMesh {
  std::vector<Vec3> vertices;  // m, after scaling; not welded (the caller welds with its own tolerance)
  std::vector<std::array<int, 3>> triangles;
};

// Throws InputError naming the file for a missing file, an unknown extension, a file without faces,
// a non-positive scale or a face with fewer than three corners; and, before VTK reads the file, for an
// OBJ face corner whose vertex, texture or normal index has no line to refer to, and a binary STL shorter
// than the triangle count of its header (VTK's readers crash or allocate gigabytes on those).
TriangleMesh read_triangle_mesh(const std::string& path, double scale = 1.0);

}  // namespace polydem
