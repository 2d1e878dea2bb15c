// A branch: a new run that starts from another run's checkpoint with some scene keys changed
// (polydem-solve --branch PARENT_DIR --out DIR --set key=value ...).
//
// Rationale
// ---------
// Some questions are about what happens from a state on, not about how the state was reached: does
// letting the dead zones of a 15 kg cube bed sleep change what is left in the hopper; would the flow
// stop hold if the run went on to 20 s. Asked with two runs from t = 0, the answer costs two whole runs
// and mixes the change with everything that differs before it. A branch answers it from one state: the
// parent's checkpoint (or a finished parent's final_state.bin), continued under the changed keys, so
// the branch and the parent (continued by --resume) differ only by the change from the branch point on.
//
// What may change is a property of the key, marked in the one scene-key table (scene_loader.cpp,
// `branchable`; --list-keys says so): keys that act only on what happens next (the end time, sleeping,
// the flow-stop thresholds and switch, the checkpoint interval). Everything that made the state (the
// fill, the shapes, the contact law, the time step, the geometry) must be the parent's, and the parent's
// scene files must still be the bytes the checkpoint was written with (its input hash); otherwise the
// branch is refused, naming the keys. The time step in particular stays: the run's step count, frame
// and mass schedules and the flow-stop snapshots are all counted in steps of it.
//
// The branch directory is a whole run from t = 0: the parent's frames up to the checkpoint are linked
// (or copied) into it and its mass.csv holds the parent's rows, so every postproc command reads it as
// any run. Its run.json records the parent in "branched_from" (directory, step, time, scene, overrides,
// binary, the clocks at the branch point and the changed keys with both values); its timeline and
// processor time continue the parent's, so the branch's own cost is its figure less the parent's.
// With no key changed and the same binary a branch continues bitwise as --resume would (a test).
// Another binary may branch from a checkpoint of any format it reads; run.json then records both binaries
// and the branch is a new run of the new binary, not a continuation of the old one's arithmetic.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "polydem/checkpoint.hpp"
#include "polydem/scene.hpp"

namespace polydem {

// The file a branch of the run in `parent` starts from: its checkpoint.bin (a running or stopped run),
// else its final_state.bin (a finished one). Throws InputError when it has neither.
std::filesystem::path branch_source(const std::filesystem::path& parent);

// The branch's record (run.hpp, BranchOrigin) of `checkpoint`, read from the run in `parent`, for the
// scene `branch`: where it leaves the parent, and each changed key, "key: parent value -> branch
// value" in key-table order, against the parent's scene loaded again from the file and overrides the
// checkpoint recorded. Throws InputError (naming `label`) when the parent's files are no longer those
// of the checkpoint (input hash), when a changed key is not branchable (naming every such key), or when
// the state does not fit the branch's scene (check_checkpoint_state).
BranchOrigin check_branch(const Checkpoint& checkpoint, const std::filesystem::path& parent,
                          const Scene& branch, const std::string& label);

// Fits the checkpoint's state to the branch's scene: with sleeping off in the branch, every body is
// awake and its slow clock zero (a sleeping body would otherwise stay frozen, as nothing would wake it).
void adapt_to_branch(Checkpoint& checkpoint, const Scene& branch);

// The parent's frames 0 .. count - 1 (particles_NNNNNN.vtu, walls_NNNNNN.vtu), checked to be on disk
// (InputError naming the first missing one) before anything is written.
std::vector<std::filesystem::path> parent_frames(const std::filesystem::path& parent, int count);

// Those frames into `directory`, as hard links where the file system allows, else copies. On a failure
// the ones already made are removed and OutputError names the file.
void take_parent_frames(const std::vector<std::filesystem::path>& frames,
                        const std::filesystem::path& directory);

}  // namespace polydem
