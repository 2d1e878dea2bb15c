// The scenes the checkpoint_file seeds (corpus/checkpoint_file/) were written for: design 1 of the source
// tree with a few bodies settling on the closed gate (pairs, wall springs and prism planes in the state),
// spheres and cubes. One list for the fuzz harness and for the test that the seeds still decode
// (tests/solver/checkpoint_resume_test.cpp), so the two cannot drift apart.
#pragma once

#include <string>
#include <vector>

#include "polydem/scene_loader.hpp"

namespace polydem::fuzz {

inline std::vector<Scene> checkpoint_seed_scenes(const std::string& source_dir) {
  const std::vector<std::string> common = {"fill.mass=0.05",
                                           "hopper.gate_open_start=5",
                                           "hopper.gate_open_end=5.1",
                                           "stop.enabled=false",
                                           "output.frame_interval=0.05",
                                           "output.mass_interval=0.01",
                                           "output.checkpoint_interval=0"};
  std::vector<Scene> out;
  for (const std::string shape : {"sphere", "ps3"}) {
    std::vector<std::string> overrides = common;
    overrides.push_back("particles.shape=" + shape);
    out.push_back(load_scene(source_dir + "/hoppers/design1.cfg", overrides));
  }
  return out;
}

}  // namespace polydem::fuzz
