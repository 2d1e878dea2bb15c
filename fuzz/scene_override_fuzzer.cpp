// Fuzz target: the --set override parser. Each line of the input is one "section.key=value" override
// applied over the shipped design-1 scene, through polydem::load_scene as polydem-solve calls it.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_input.hpp"
#include "polydem/error.hpp"
#include "polydem/scene_loader.hpp"
#include "scene_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path& scene = polydem::fuzz::provide_scene_meshes();
  std::vector<std::string> overrides;
  std::string_view rest = polydem::fuzz::as_text(data, size);
  while (!rest.empty()) {
    const auto newline = rest.find('\n');
    overrides.emplace_back(rest.substr(0, newline));
    if (newline == std::string_view::npos) break;
    rest.remove_prefix(newline + 1);
  }
  try {
    polydem::fuzz::check_scene(polydem::load_scene(scene.string(), overrides));
  } catch (const polydem::InputError&) {
  }
  return 0;
}
