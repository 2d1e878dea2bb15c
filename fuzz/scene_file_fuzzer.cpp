// Fuzz target: a scene file's text through polydem::load_scene, the entry point polydem-solve uses.
// The file sits at SCRATCH/hoppers/scene.cfg beside SCRATCH/meshes, a copy of fuzz/scene_meshes/: small
// stand-ins under the names the loader looks for (cls1.clu, ps1.obj, ...), so that inputs naming a shape
// reach the template code without the seconds the real CLS1 takes to integrate.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>

#include "fuzz_input.hpp"
#include "polydem/error.hpp"
#include "polydem/scene_loader.hpp"
#include "scene_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  polydem::fuzz::provide_scene_meshes();
  const std::filesystem::path file = polydem::fuzz::write_input("hoppers/scene.cfg", data, size);
  try {
    polydem::fuzz::check_scene(polydem::load_scene(file.string()));
  } catch (const polydem::InputError&) {
  }
  return 0;
}
