// The run driver: steps a Solver to the end time, or to the flow stop (Scene::stop), and is the observer
// of the run: frames at the frame interval, the mass record at the mass interval, run.json, and a
// progress line on a terminal.
//
// Why a flow stop: Table 4 of Hoehner et al. (2012) is the residual mass at t = 20 s, yet a flat-bottom
// hopper stops discharging seconds earlier and the rest of the 20 s is a still bed, costly for clusters
// and polyhedra. A run with stop.enabled ends once no body has been discharged for stop.idle_time, the
// kinetic energy per kilogram in the hopper is at most stop.kinetic_energy and no body in the hopper has
// moved faster than stop.max_speed on average over the last idle time (or the hopper is empty), never
// before the orifice is fully open plus stop.margin. The speed bound matters: without rolling resistance a
// single sphere rolls across a flat floor at a constant speed, a motion the bulk energy of a large bed
// hides. It is a mean over the idle time (distance moved, from a position snapshot, over the time since),
// not the speed at the record, because the paper's law has no tangential dashpot: a resting bed of cubes
// keeps bodies rocking in place at 5-10 mm/s with amplitudes of a tenth of a millimetre (the 15 kg cube
// bed of design 1, 0.4 s after its last discharge), which an instantaneous bound never lets through while
// they go nowhere. run.json records why and when it stopped and the evidence (last discharge, the energy
// at the stop and its largest value over the idle window, the fastest mean speed and the fastest body at
// the stop), so a reader can judge that nothing would have left by the end time.
//
// run.json (written with nlohmann::json, so doubles round-trip and NaN becomes null) also records the
// provenance: scene file and the files it includes, a hash of the resolved scene and of the shape and
// mesh files (Scene::input_hash), seed, binary version, git commit when the build knows it, a hash of the
// executable, threads, wall time and status. And it records the bed when the gate starts to open: body
// count, bodies still waiting to be poured, bed height and kinetic energy.
//
// The run's lifecycle (solver/DESIGN.md, "Run lifecycle"): run.json is rewritten at every frame with status
// "running", the time of the update and the process that writes it (pid, host, boot id, the process's start
// time), so a reader can tell a live run from a killed one: only the end of the run writes "finished",
// "failed" or "interrupted". A stop request (the CLI's SIGINT/SIGTERM handler sets RunOptions::stop_signal)
// ends the run at the end of the current step: a checkpoint, the frame and mass rows it owes, run.json
// "interrupted" with the step and time reached. A write that fails (disk full) throws OutputError after
// recording "failed". Checkpoints (checkpoint.hpp) are also written every output.checkpoint_interval s of
// wall time; RunOptions::resume continues a run from one, writing the rest of the series as the
// uninterrupted run would have.
#pragma once

#include <csignal>
#include <cstdint>
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "polydem/solver.hpp"

namespace polydem {

struct Checkpoint;  // checkpoint.hpp

// Where a branch (polydem-solve --branch, branch.hpp) left the run it started from: recorded in the
// branch's run.json as "branched_from".
struct BranchOrigin {
  std::filesystem::path parent;  // the parent's run directory, absolute
  std::int64_t step = 0;         // the parent's checkpoint: step and simulated time (s)
  double time = 0.0;
  std::string parent_scene_file;
  std::vector<std::string> parent_overrides;
  std::string parent_binary_hash;  // of the binary that wrote the checkpoint
  // The parent's processor and wall seconds at the checkpoint: the branch's own cost is its run.json
  // figures less these (its timeline continues the parent's).
  double parent_cpu_seconds = 0.0, parent_wall_seconds = 0.0;
  // Each key whose resolved value differs, "key: parent value -> branch value", in key-table order.
  std::vector<std::string> changed;
};

struct RunOptions {
  std::filesystem::path output_directory;
  bool overwrite = false;    // replace an earlier run's files in output_directory
  bool progress = false;     // print a progress line (to the log stream, with carriage returns)
  std::string command_line;  // echoed in run.json
  // Wall-clock seconds between log lines (one line each, no carriage return) when progress is off; 0:
  // none. For runs under nohup or with stderr in a file, where the progress line would not show.
  double log_interval = 0.0;
  // A flag set asynchronously (a signal handler) to the number of the signal that asks the run to stop;
  // the run stops at the end of the step in which it sees a non-zero value. nullptr: never asked.
  const volatile std::sig_atomic_t* stop_signal = nullptr;
  // How the scene was loaded (the absolute scene file path and the overrides), recorded in checkpoints so
  // that --resume can load it again.
  std::string scene_file;
  std::vector<std::string> scene_overrides;
  // Continue the run in output_directory from this checkpoint (already checked against the solver's scene
  // with check_checkpoint) instead of starting at t = 0; run() moves its state into the solver.
  Checkpoint* resume = nullptr;
  // With resume: the checkpoint is another run's (a branch): output_directory is a new run that starts
  // from it, and run.json records this instead of a resume.
  const BranchOrigin* branch = nullptr;
};

enum class StopReason { kEndTime, kFlowStopped, kHopperEmpty, kInterrupted };
// "end_time", "flow_stopped", "hopper_empty", "interrupted"
const char* stop_reason_name(StopReason reason);

// The bed when the gate starts to open (the first step at or after hopper.gate_open_start).
struct BedRecord {
  bool taken = false;
  double time = 0.0;               // s
  std::size_t bodies = 0;          // live bodies
  std::size_t bodies_waiting = 0;  // of the pour, not yet inserted
  // m above the orifice plane: the 0.99 quantile of the body tops (centre + bounding radius), so a few
  // bodies resting on the heap do not count, and the highest top.
  double height = 0.0;
  double top = 0.0;
  double kinetic_energy = 0.0;  // J/kg of the bodies in the hopper
  double max_speed = 0.0;       // m/s, the fastest body in the hopper
  bool settled = false;         // kinetic_energy <= stop.kinetic_energy (a bulk measure: one body may rattle)
};

// Where the bodies in the hopper were at one time: the flow stop's reference for how far each has moved
// (taken every stop.idle_time / kSnapshotsPerIdle from the earliest stop minus the idle time; the one
// compared is the newest at least the idle time old). Ids ascending, one centre per id.
struct PositionSnapshot {
  double time = 0.0;  // s
  std::vector<BodyId> ids;
  std::vector<Vec3> positions;  // m
};
inline constexpr int kSnapshotsPerIdle = 4;

PositionSnapshot position_snapshot(const World& world);
// The largest distance a body in the hopper has moved since `since`, over the time since: +inf when one
// is not in it (or no time has passed), 0 when the hopper holds no body.
double fastest_mean_speed(const World& world, const PositionSnapshot& since);

// One row per frame: how fast the run went where, for speed estimates over a window of the run.
struct FrameTiming {
  double time = 0.0;          // s, simulated
  double wall_seconds = 0.0;  // since the start of the run
  double cpu_seconds = 0.0;   // processor time of the process since the start of the run (all threads)
  std::int64_t steps = 0;
  double body_steps = 0.0;
  std::size_t bodies = 0;
};

struct RunSummary {
  std::int64_t steps = 0;
  double wall_seconds = 0.0;
  double body_steps = 0.0;  // sum over steps of the live body count
  std::uint64_t state_hash = 0;
  int frames = 0;
  HopperMass final_mass;
  StopReason stop_reason = StopReason::kEndTime;
  int interrupted_by = 0;            // the signal that stopped the run (stop_reason kInterrupted), else 0
  double stop_time = 0.0;            // s
  double last_discharge_time = 0.0;  // s, the last mass record at which a body had newly been discharged
  BedRecord bed;
  std::vector<FrameTiming> timeline;
};

// Refuses (InputError) a directory that holds an earlier run unless overwrite is set, in which case the
// earlier run's files (and only those) are removed. Creates the directory and checks that a file can be
// created in it (InputError naming it and the system's reason otherwise). Call before anything else is
// written.
void prepare_output_directory(const std::filesystem::path& directory, bool overwrite);

// Runs to the scene's end time, the flow stop or a stop request (RunSummary::interrupted_by). On
// SimulationError the frames written so far stay, run.json records the failure and mass.csv the record
// up to it, and the error is rethrown. On OutputError (a file could not be written) the files already in
// place stay whole, run.json records the failure if it still can be written, and the error is rethrown.
RunSummary run(Solver& solver, const RunOptions& options, std::ostream& log);

// The bed record of the solver's current state.
BedRecord measure_bed(const Solver& solver);

std::string hash_hex(std::uint64_t hash);

// FNV-1a over the executable's bytes (computed once): identifies the binary a run came from even when its
// version string and git commit are the same (a local rebuild). Empty when /proc/self/exe cannot be read.
std::string binary_hash();
// The version and the git commit this library was built from ("unknown" when the build did not know).
std::string polydem_version();
std::string git_commit();

// Refuses (InputError) to resume the run in `directory` when its run.json says it has finished, or that
// it is still running (its process is alive on this machine).
void check_resumable(const std::filesystem::path& directory);

}  // namespace polydem
