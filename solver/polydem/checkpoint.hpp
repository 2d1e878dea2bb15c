// Checkpoints: the whole state of a run in one binary file (checkpoint.bin in the run directory), from
// which `polydem-solve --resume RUN_DIR` continues bitwise as if the run had never stopped.
//
// What is in it: every per-body array through World's body registry (a new array is carried without an
// edit here), the rest of the World (time, step, wall poses, the mass ledger, the pour's next batch and
// id), the contact store with every history (springs, common planes with FCP's cached features, wall
// springs and prism planes), where the neighbour lists were last built (Solver::NeighbourBasis: a resume
// rebuilds them there, which gives back the same lists and keeps every pair's history), the work counters
// and the stage profile, and the run driver's bookkeeping (frames listed, mass.csv rows, the flow-stop
// clock and position snapshots, the bed record, the frame timeline). The body poses are recomputed.
// There is no random state to carry: the seed is used once, by the fill, when the scene loads.
//
// The layout (solver/DESIGN.md, "Run lifecycle"): a 32-byte header — magic "PDEMCKPT", format version
// (u32), byte-order mark 0x01020304 (u32), payload length (u64), FNV-1a 64 of the payload (u64) — then the
// payload, native little-endian, in tagged sections: origin (binary version, git commit, binary hash, the
// scene's input hash, scene file and overrides), world, contacts, solver, run. Each part is described once
// (checkpoint.cpp, the io() functions) and that description both writes and reads it.
//
// A checkpoint is refused (InputError, the CLI's exit 2) when it is truncated or corrupt (length, checksum),
// of a format version this binary does not read, written by another binary (a resume is bitwise only in the
// same code), for another scene (input hash), or when its state does not fit the scene (array sizes,
// templates, pair indices).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "polydem/run.hpp"
#include "polydem/solver.hpp"

namespace polydem {

// Bump it with any change to what an io() function writes: a reader of another layout would otherwise
// call the file malformed, or misread it. 2: the stage profile's posed_polyhedron_steps (2657640). 3: the
// flow stop's position snapshots. 4: a branch's branched_from record, at the end of the run section.
inline constexpr std::uint32_t kCheckpointFormatVersion = 4;
// The oldest format still read. Format 3 differs only by the missing branch record (read as none), so the
// checkpoints of runs made before format 4 can still be branched and replayed; a resume is refused anyway
// unless the binary is the one that wrote them (check_checkpoint).
inline constexpr std::uint32_t kOldestReadableFormat = 3;

// Who wrote a checkpoint, and from what input: compared on resume, and how the CLI reloads the scene.
struct CheckpointOrigin {
  std::string polydem_version;
  std::string git_commit;
  std::string binary_hash;             // FNV-1a of the executable (run.hpp: binary_hash())
  std::uint64_t scene_hash = 0;        // Scene::input_hash
  std::string scene_file;              // absolute path of the scene file
  std::vector<std::string> overrides;  // the --set values (and --end-time, --frame-interval), in order
};

// The run driver's state besides the solver's (run.cpp gives it meaning).
struct RunBookkeeping {
  std::vector<double> frame_times;    // s: frames 0 .. n-1 as run.pvd lists them
  std::int64_t last_frame_step = -1;  // step of the last frame
  std::string mass_rows;              // mass.csv without its header line
  std::int64_t mass_last_step = -1;   // step of the last mass.csv row
  std::int64_t steps = 0;             // steps taken since t = 0, over every session
  double body_steps = 0.0;
  double wall_seconds = 0.0;  // s of wall time and of processor time so far, over every session
  double cpu_seconds = 0.0;
  double last_discharge_time = 0.0;
  std::int64_t discharged_so_far = 0;
  std::vector<std::pair<double, double>> idle_energy;  // (time, J/kg) of the flow-stop window
  std::vector<PositionSnapshot> position_snapshots;    // the flow stop's, oldest first
  double next_snapshot_time = 0.0;                     // s
  BedRecord bed;
  std::vector<FrameTiming> timeline;
  std::string started_at_utc;
  std::int64_t resumes = 0;  // how often the run has been resumed before this checkpoint was written
  // A branch's "branched_from" record (run.json, branch.hpp) as JSON text, so a resumed branch keeps it;
  // empty for a run that is not a branch.
  std::string branched_from;
};

// Where the neighbour lists of a solver were last built: call observe() once the solver is made (or
// restored) and after every step; it copies the pose whenever profile().neighbour_rebuilds has grown.
class NeighbourTracker {
 public:
  void observe(const Solver& solver);
  // After a restore: the basis the checkpoint held, and the solver's count as seen.
  void reset(const Solver& solver, Solver::NeighbourBasis basis);
  const Solver::NeighbourBasis& basis() const { return basis_; }

 private:
  long long seen_ = -1;
  Solver::NeighbourBasis basis_;
};

struct Checkpoint {
  CheckpointOrigin origin;
  World world;
  Solver::NeighbourBasis basis;
  std::array<ContactWork, kPairKindCount> work{};
  StageProfile profile;
  RunBookkeeping run;
};

// The file's bytes for the solver's current state (at the end of a step).
std::string encode_checkpoint(const CheckpointOrigin& origin, const Solver& solver,
                              const Solver::NeighbourBasis& basis, const RunBookkeeping& run);
// Parses a checkpoint's bytes; throws InputError "LABEL: ..." saying what is wrong (truncated, corrupt,
// another format version, malformed). Checks only the file itself: see check_checkpoint.
Checkpoint decode_checkpoint(std::string_view bytes, const std::string& label);
Checkpoint read_checkpoint(const std::filesystem::path& file);
// Sets the header's payload length and checksum to fit the bytes after the header: for tests and the
// fuzz target, which edit checkpoints and want the edit to reach the parser.
void reseal_checkpoint(std::string& bytes);
// Writes atomically (checkpoint.bin.tmp, then rename): the previous checkpoint stays until the new one is
// whole. Throws OutputError.
void write_checkpoint(const std::filesystem::path& file, const std::string& bytes);

// This binary and a scene as the origin of a checkpoint written now.
CheckpointOrigin current_origin(const Scene& scene, const std::string& scene_file,
                                const std::vector<std::string>& overrides);
// Refuses (InputError naming `label`) a checkpoint of another binary or scene, or whose state does not fit
// the scene: array sizes, template indices and kinds, pair indices and order, wall counts.
void check_checkpoint(const Checkpoint& checkpoint, const CheckpointOrigin& current, const Scene& scene,
                      const std::string& label);
// The part of check_checkpoint that looks at the state alone: every number finite, every body made as its
// template and within reach of the walls, pair lists sorted with indices in range, prism planes on
// existing triangles (what a checksum-valid but edited file could hold; the fuzz target calls it).
void check_checkpoint_state(const Checkpoint& checkpoint, const Scene& scene, const std::string& label);
// The solver continues from the checkpoint's state (Solver::restore); the tracker from its basis.
void restore_checkpoint(Solver& solver, Checkpoint& checkpoint, NeighbourTracker& tracker);

}  // namespace polydem
