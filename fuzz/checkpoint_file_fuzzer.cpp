// Fuzz target: a checkpoint.bin through decode_checkpoint (header, checksum, the tagged sections), an
// accepted one through check_checkpoint_state against the scene it was written for, then restored into a
// solver (Solver::restore rebuilds the neighbour lists at its basis) for one step. Each input is tried
// twice: as it is, and resealed (the header's length and checksum made to fit), so that mutations reach
// the parser and the state checks instead of stopping at the checksum. The binary and scene-hash checks
// of check_checkpoint are left out: the seeds were written by polydem-solve, not by this executable.
//
// The scenes are design 1 of the source tree with the overrides of checkpoint_seed_scenes.hpp; the seeds in
// corpus/checkpoint_file/ are checkpoints of these scenes (fuzz/README.md says how they were made), and a
// checkpoint is checked against the scene whose input hash it records (spheres when none matches).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "checkpoint_seed_scenes.hpp"
#include "fuzz_input.hpp"
#include "polydem/checkpoint.hpp"
#include "polydem/error.hpp"
#include "polydem/scene_loader.hpp"

#ifndef POLYDEM_SOURCE_DIR
#error "POLYDEM_SOURCE_DIR must name the source tree (fuzz/CMakeLists.txt sets it)"
#endif

namespace {

using namespace polydem;

const std::vector<Scene>& scenes() {
  static const std::vector<Scene> loaded = fuzz::checkpoint_seed_scenes(POLYDEM_SOURCE_DIR);
  return loaded;
}

void try_checkpoint(const std::string& bytes) {
  try {
    Checkpoint c = decode_checkpoint(bytes, "checkpoint.bin");
    const Scene* scene = &scenes().front();
    for (const Scene& s : scenes()) {
      if (s.input_hash == c.origin.scene_hash) scene = &s;
    }
    check_checkpoint_state(c, *scene, "checkpoint.bin");
    const std::int64_t step = c.world.step;
    const std::size_t bodies = c.world.body_count();
    Solver solver(*scene, 1);
    NeighbourTracker tracker;
    restore_checkpoint(solver, c, tracker);
    fuzz::fuzz_check(solver.world().step == step && solver.world().body_count() == bodies,
                     "the restored world is not the checkpoint's");
    solver.step();
    fuzz::fuzz_check(solver.world().step == step + 1, "the restored solver did not step");
  } catch (const InputError&) {
  } catch (const SimulationError&) {  // an edited state may be unstable: the run would stop with exit 3
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string bytes(reinterpret_cast<const char*>(data), size);
  try_checkpoint(bytes);
  if (bytes.size() >= 32) {
    reseal_checkpoint(bytes);
    try_checkpoint(bytes);
  }
  return 0;
}
