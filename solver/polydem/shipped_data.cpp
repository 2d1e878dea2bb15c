#include "polydem/shipped_data.hpp"

#include <algorithm>
#include <system_error>

// Both set for this file alone by solver/CMakeLists.txt, so changing the install prefix recompiles
// one file, not the engine.
#ifndef POLYDEM_INSTALLED_MESH_DIR
#define POLYDEM_INSTALLED_MESH_DIR ""
#endif
#ifndef POLYDEM_SOURCE_MESH_DIR
#define POLYDEM_SOURCE_MESH_DIR ""
#endif

namespace polydem {

std::vector<std::filesystem::path> shipped_mesh_dirs() {
  namespace fs = std::filesystem;
  std::vector<fs::path> candidates;
  std::error_code error;
  const fs::path binary = fs::read_symlink("/proc/self/exe", error);  // Linux; skipped elsewhere
  if (!error) candidates.push_back(binary.parent_path().parent_path() / "share" / "polydem" / "meshes");
  candidates.emplace_back(POLYDEM_INSTALLED_MESH_DIR);
  candidates.emplace_back(POLYDEM_SOURCE_MESH_DIR);

  std::vector<fs::path> dirs;
  for (const fs::path& dir : candidates) {
    if (dir.empty() || !fs::is_directory(dir, error)) continue;
    const fs::path canonical = fs::weakly_canonical(dir, error);
    const fs::path& key = error ? dir : canonical;
    if (std::find(dirs.begin(), dirs.end(), key) == dirs.end()) dirs.push_back(key);
  }
  return dirs;
}

}  // namespace polydem
