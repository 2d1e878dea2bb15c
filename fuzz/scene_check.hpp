// Shared by the two scene targets: the scratch layout the loader expects and the contract of a loaded
// Scene that every accepted input must meet.
#pragma once

#include <filesystem>

#include "polydem/scene.hpp"

namespace polydem::fuzz {

// Creates (once) SCRATCH/meshes with the small stand-in templates of fuzz/scene_meshes/ and
// SCRATCH/hoppers/design1.cfg, the shipped design-1 scene; returns the scene's path.
const std::filesystem::path& provide_scene_meshes();

// Aborts unless the scene is usable: positive finite time step, end time and intervals, finite gravity,
// templates of positive finite mass and size, every body on a template with a finite pose.
void check_scene(const Scene& scene);

}  // namespace polydem::fuzz
