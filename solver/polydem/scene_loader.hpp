// Turns a scene file (INI, read with Boost.Program_options' config-file parser) plus command-line
// overrides into a validated Scene. This is the only place where scene text is parsed; every error names
// the file, the line and the key, and what was expected.
//
// A scene file may start with `include = OTHER.cfg` lines (before its first [section]): the included
// file's values are read first and the including file's own values replace them, so the six hopper
// designs share one base file instead of six copies that drift. Paths written in a file (includes,
// particles.mesh_dir, particles.shape_file, walls.meshes) resolve against the directory of the file
// that wrote them; defaults and --set values against the directory of the scene file.
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "polydem/scene.hpp"

namespace polydem {

// What a key's value is, so that run.json can store it typed.
enum class SceneValueType { kReal, kInteger, kBool, kText, kVector };

// One documented scene key.
struct SceneKey {
  std::string name;           // "section.key"
  std::string default_value;  // as written in a scene file
  std::string unit;           // SI unit, or "-" for dimensionless, "" for text
  std::string doc;            // one line: what it means and its valid range
  SceneValueType type = SceneValueType::kText;
  bool branchable = false;  // may differ between a run and a branch of it (branch.hpp)
};

// Every key the loader accepts, in documentation order.
const std::vector<SceneKey>& scene_keys();

// overrides: "section.key=value" strings (from --set), applied over the file's values.
// Throws InputError.
Scene load_scene(const std::string& path, const std::vector<std::string>& overrides = {});

// Same, from text already in memory; `label` stands in for the file name in messages and relative mesh
// paths resolve against `base_dir`.
Scene load_scene_text(const std::string& text, const std::string& label, const std::string& base_dir,
                      const std::vector<std::string>& overrides = {});

// Prints the key table, as aligned text (--list-keys) or as a Markdown table (hoppers/README.md).
void print_scene_keys(std::ostream& out, bool markdown = false);

}  // namespace polydem
