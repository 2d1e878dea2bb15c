#include "polydem/branch.hpp"

#include <algorithm>
#include <map>
#include <set>
#include <system_error>

#include "polydem/atomic_file.hpp"
#include "polydem/error.hpp"
#include "polydem/frame_writer.hpp"
#include "polydem/output_contract.hpp"
#include "polydem/scene_loader.hpp"

namespace polydem {

std::filesystem::path branch_source(const std::filesystem::path& parent) {
  for (const std::string_view name : {contract::kCheckpointName, contract::kFinalStateName}) {
    const std::filesystem::path file = parent / name;
    if (std::filesystem::exists(file)) return file;
  }
  throw InputError(parent.string() +
                   ": no checkpoint.bin or final_state.bin to branch from (a running or stopped run writes "
                   "its checkpoint every output.checkpoint_interval s of wall time, a finished run its final "
                   "state)");
}

BranchOrigin check_branch(const Checkpoint& checkpoint, const std::filesystem::path& parent_dir,
                          const Scene& branch, const std::string& label) {
  const CheckpointOrigin& o = checkpoint.origin;
  const Scene parent = load_scene(o.scene_file, o.overrides);
  if (parent.input_hash != checkpoint.origin.scene_hash)
    throw InputError(label +
                     ": the parent's scene is no longer the one its checkpoint was written with (input "
                     "hash " +
                     hash_hex(checkpoint.origin.scene_hash) + ", now " + hash_hex(parent.input_hash) +
                     "): its scene file, an override or a shape or mesh file changed since");
  const std::map<std::string, std::string> before(parent.resolved.begin(), parent.resolved.end());
  const std::map<std::string, std::string> after(branch.resolved.begin(), branch.resolved.end());
  auto value = [](const std::map<std::string, std::string>& m, const std::string& key) {
    const auto it = m.find(key);
    return it == m.end() ? std::string("(absent)") : it->second;
  };
  std::vector<std::string> changed, refused;
  std::set<std::string> seen;
  auto consider = [&](const std::string& key, bool branchable) {
    if (!seen.insert(key).second) return;
    const std::string was = value(before, key), now = value(after, key);
    if (was == now) return;
    (branchable ? changed : refused).push_back(key + ": " + was + " -> " + now);
  };
  for (const SceneKey& k : scene_keys()) consider(k.name, k.branchable);
  // Resolved entries that are not table keys (none today) are part of the state's making.
  for (const auto& [key, v] : before) consider(key, false);
  for (const auto& [key, v] : after) consider(key, false);
  if (!refused.empty()) {
    std::string list;
    for (const std::string& r : refused) list += (list.empty() ? "" : "; ") + r;
    std::string allowed;
    for (const SceneKey& k : scene_keys())
      if (k.branchable) allowed += (allowed.empty() ? "" : ", ") + k.name;
    throw InputError(label + ": a branch may change only what acts from the branch point on (" + allowed +
                     "), not " + list + "; start a new run for that");
  }
  check_checkpoint_state(checkpoint, branch, label);
  BranchOrigin origin;
  origin.parent = parent_dir;
  origin.step = checkpoint.world.step;
  origin.time = checkpoint.world.time;
  origin.parent_scene_file = o.scene_file;
  origin.parent_overrides = o.overrides;
  origin.parent_binary_hash = o.binary_hash;
  origin.parent_cpu_seconds = checkpoint.run.cpu_seconds;
  origin.parent_wall_seconds = checkpoint.run.wall_seconds;
  origin.changed = std::move(changed);
  return origin;
}

void adapt_to_branch(Checkpoint& checkpoint, const Scene& branch) {
  if (branch.sleep.enabled) return;
  World& w = checkpoint.world;
  std::fill(w.asleep.begin(), w.asleep.end(), std::uint8_t{0});
  std::fill(w.slow_time.begin(), w.slow_time.end(), 0.0);
}

std::vector<std::filesystem::path> parent_frames(const std::filesystem::path& parent, int count) {
  std::vector<std::filesystem::path> frames;
  for (int k = 0; k < count; ++k) {
    for (const std::string_view prefix : {contract::kParticlesPrefix, contract::kWallsPrefix}) {
      frames.push_back(parent / FrameWriter::frame_name(prefix, k));
      if (!std::filesystem::is_regular_file(frames.back()))
        throw InputError(frames.back().string() + ": missing: the parent's checkpoint lists " +
                         std::to_string(count) + " frames, and a branch starts with them");
    }
  }
  return frames;
}

void take_parent_frames(const std::vector<std::filesystem::path>& frames,
                        const std::filesystem::path& directory) {
  namespace fs = std::filesystem;
  std::vector<fs::path> made;
  for (const fs::path& from : frames) {
    const fs::path to = directory / from.filename();
    std::error_code ec;
    fs::create_hard_link(from, to, ec);
    if (ec) fs::copy_file(from, to, fs::copy_options::overwrite_existing, ec);
    if (ec) {
      const int error_number = ec.value();
      for (const fs::path& p : made) fs::remove(p, ec);
      throw OutputError(to, "cannot write", error_number);
    }
    made.push_back(to);
  }
}

}  // namespace polydem
