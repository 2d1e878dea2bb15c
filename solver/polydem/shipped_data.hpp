// Where the shapes that ship with polydem (meshes/cls1.clu, ps1.obj, cube.obj, ...) are found.
//
// A scene names the shipped shapes (particles.shape = cls1 ...) and finds their files through
// particles.mesh_dir, which defaults to ../meshes beside the scene file: right for hoppers/*.cfg in the
// source tree and in an installed share/polydem/, wrong for a scene a user copied elsewhere. When the
// key was left at its default and that directory lacks the file, the loader looks in the places below,
// in this order, so a copied scene still runs; the error for a file found nowhere lists them.
#pragma once

#include <filesystem>
#include <vector>

namespace polydem {

// 1. share/polydem/meshes beside the running binary's bin/ (a relocated install);
// 2. the install prefix's share/polydem/meshes, fixed when cmake configured the build;
// 3. the meshes/ of the source tree the binary was built from (a build that was never installed).
// Directories that do not exist are left out.
std::vector<std::filesystem::path> shipped_mesh_dirs();

}  // namespace polydem
