// Shared by the two mesh targets: read a polyhedron template and check what an accepted mesh must be.
#pragma once

#include <filesystem>

namespace polydem::fuzz {

// PolyhedronShape::read on the file; InputError is an accepted outcome. An accepted shape must have a
// positive finite volume, mass and inertia, at least four faces, and face loops that name its vertices.
void read_polyhedron(const std::filesystem::path& file);

}  // namespace polydem::fuzz
