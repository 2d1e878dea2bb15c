// Shared by the two mesh targets: read a polyhedron template and check what an accepted mesh must be.
#pragma once

#include <filesystem>
#include <string_view>

namespace polydem::fuzz {

// PolyhedronShape::read on the file; InputError is an accepted outcome. An accepted shape must have a
// positive finite volume, mass and inertia, at least four faces, and face loops that name its vertices.
void read_polyhedron(const std::filesystem::path& file);

// Inputs that hit a defect of VTK 9.2's readers which polydem's mesh_file.cpp does not guard against yet
// (fuzz/crashes/, fuzz/README.md). The harnesses skip them so that a campaign explores past a finding
// already recorded instead of stopping on it again and again; each is reported, with its reproducer,
// until read_triangle_mesh guards it, and then its filter goes.
//   OBJ: a face corner naming a texture coordinate or normal ("f 1/1", "f 1/3/1") that the file does
//        not define makes vtkOBJReader read through a null pointer (SIGSEGV) or free with the wrong
//        allocator.
//   STL: a binary header declaring far more triangles than the file holds makes vtkSTLReader allocate
//        them all first (20 GB for an 800-byte file).
bool obj_hits_known_vtk_defect(std::string_view text);
bool stl_hits_known_vtk_defect(std::string_view bytes);

}  // namespace polydem::fuzz
