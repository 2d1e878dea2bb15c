// polydem-solve: the command-line front of the engine. Parses options, loads the scene, runs it and
// reports; all the work is in the library. Every failure ends in one message and an exit code of the
// project's convention (kUsage below), so scripts and the study workflow can tell bad input from a run
// that blew up and from a bug.
//
// Signals: SIGINT and SIGTERM only set a flag (all a handler may safely do); the run stops at the end of
// the current step, writes what it owes and exits 128 + the signal number. The handler is one-shot, so a
// second Ctrl-C kills at once, leaving what a SIGKILL leaves (solver/DESIGN.md, "Run lifecycle"). SIGXFSZ is
// ignored so that the file-size limit shows as a write error (EFBIG) naming the file, like a full disk.
#include <unistd.h>

#include <csignal>

#include <tbb/info.h>

#include <array>
#include <boost/program_options.hpp>
#include <charconv>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>

#include "polydem/atomic_file.hpp"
#include "polydem/branch.hpp"
#include "polydem/checkpoint.hpp"
#include "polydem/error.hpp"
#include "polydem/output_contract.hpp"
#include "polydem/run.hpp"
#include "polydem/scene_loader.hpp"
#include "polydem/solver.hpp"

namespace po = boost::program_options;
namespace fs = std::filesystem;

namespace {

constexpr int kExitInput = 2;
constexpr int kExitSimulation = 3;
constexpr int kExitInternal = 70;  // EX_SOFTWARE of sysexits.h
constexpr int kExitOutput = 74;    // EX_IOERR of sysexits.h: the disk, not the input nor a bug

// The one piece of global state: a signal handler can reach nothing else.
volatile std::sig_atomic_t g_stop_signal = 0;

extern "C" void request_stop(int signal) {
  g_stop_signal = signal;
}

void install_signal_handlers() {
  struct sigaction action {};
  action.sa_handler = request_stop;
  sigemptyset(&action.sa_mask);
  // SA_RESTART: a write in progress when the signal arrives completes instead of failing with EINTR.
  action.sa_flags = SA_RESTART | SA_RESETHAND;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

// Prints `message` on stderr once a step has lasted `after` and is still going (loading a scene with a
// cluster template computes the union's mass properties, 1.7 s for CLS1 here); silent when the step ends
// sooner, so a bad scene still ends in its one error line. finish() (or the destructor, when the step
// throws) returns before the caller prints anything else.
class SlowStepNotice {
 public:
  SlowStepNotice(std::string message, std::chrono::milliseconds after, bool enabled) {
    if (!enabled) return;
    worker_ = std::thread([this, message = std::move(message), after] {
      std::unique_lock<std::mutex> lock(mutex_);
      if (wake_.wait_for(lock, after, [this] { return done_; })) return;
      std::cerr << message << std::flush;
      printed_ = true;
    });
  }
  SlowStepNotice(const SlowStepNotice&) = delete;
  SlowStepNotice& operator=(const SlowStepNotice&) = delete;
  ~SlowStepNotice() { finish(); }

  // Ends the wait; true when the message was printed.
  bool finish() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
    }
    wake_.notify_all();
    if (worker_.joinable()) worker_.join();
    return printed_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable wake_;
  bool done_ = false;
  bool printed_ = false;
  std::thread worker_;
};

#ifndef POLYDEM_VERSION
#define POLYDEM_VERSION "unknown"
#endif

const char* kUsage = R"(Usage: polydem-solve SCENE.cfg [options]
       polydem-solve --resume RUN_DIR [--threads N] [options]
       polydem-solve --branch RUN_DIR --out NEW_DIR --set KEY=VALUE ... [options]

Runs a DEM simulation of the scene and writes a run directory:
  particles_NNNNNN.vtu, walls_NNNNNN.vtu   one pair per frame (open run.pvd in ParaView)
  mass.csv                                  mass in the hopper over time
  run.json                                  resolved scene, threads, wall time, state hash, profile

Example:
  polydem-solve hoppers/design1.cfg --out runs/design1 --threads 2
  polydem-solve hoppers/design1.cfg --set particles.friction=0.4 --set time.end_time=2 --out runs/mu04
  polydem-solve --resume runs/mu04      # continue a stopped or killed run from its checkpoint
  polydem-solve --branch runs/mu04 --out runs/mu04-sleep --set world.sleep=on

Checkpoints: checkpoint.bin in the run directory, every output.checkpoint_interval s of wall time
(default 300) and at SIGINT/SIGTERM. --resume continues bitwise as if the run had not stopped (at any
--threads), with the scene file and overrides the checkpoint recorded; a SCENE and --set given with it
replace those and must give the same scene. A checkpoint of another scene or binary, or a damaged one, is
refused (exit 2).

Branches: --branch starts a new run in --out from the checkpoint of the run in RUN_DIR (a running or
stopped run's checkpoint.bin, a finished run's final_state.bin), with the parent's scene and overrides
and the --set given on top. Only keys that act from the branch point on may change (--list-keys marks
them: the end time, sleeping, the flow-stop switch and thresholds, the checkpoint interval); the new
directory starts with the parent's frames and mass.csv rows, and run.json records the parent under
"branched_from".

Exit codes:
  0   success
  2   bad usage or bad input: unknown option, bad value, missing or corrupt scene or mesh, an output
      directory holding an earlier run; the message names the option, file, line or key; nothing written
  3   the simulation became unstable (the message names the body, the time and a smaller time step);
      the frames written so far are kept
  70  internal error: a bug in polydem, please report it with the message
  74  an output file could not be written mid-run (disk full, file-size limit, I/O error); the message
      names the file; the files already written stay whole, run.json says "failed" if it still fits
  130 stopped by SIGINT, 143 by SIGTERM, at the end of a step: a checkpoint, the frame and mass.csv
      rows of that step are written and run.json says "interrupted" with the step and time reached

When stderr is not a terminal (nohup, 2> log), a progress line is logged every --log-interval seconds.
)
Options)";

// The shortest text that reads back to the same double, so an option's value reaches the scene
// loader exactly (std::to_string prints six decimals: 1e-7 became "0.000000").
std::string exact_text(double value) {
  std::array<char, 32> buffer{};
  const auto [end, ec] = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  return ec == std::errc{} ? std::string(buffer.data(), end) : std::string("nan");
}

std::string version_text() {
  const std::string commit = polydem::git_commit();  // the one run.json and checkpoints record
  return std::string("polydem-solve ") + POLYDEM_VERSION +
         (commit == "unknown" ? " (git commit unknown)"
                              : " (git " + commit + " when the build was configured)");
}

// main's phases: read the command line (parse_command_line), find the state a resume or branch starts
// from (find_starting_state), load and check the scene (load_checked_scene), make the run directory
// ready (prepare_run_directory), run, and report (print_summary). Each failure is an exception that
// main turns into one message and the exit code of its kind.

po::options_description visible_options() {
  po::options_description visible(kUsage);
  visible.add_options()("help,h", "show this help")("version", "print the version and git commit")(
      "out,o", po::value<std::string>(), "output directory (default: runs/<scene name>)")(
      "threads,t", po::value<int>()->default_value(0),
      "worker threads, 0 = all available cores; more than are available runs as many as there are")(
      "set,s", po::value<std::vector<std::string>>()->composing(),
      "override a scene key, section.key=value (repeatable)")(
      "end-time", po::value<double>(), "override time.end_time, s")("frame-interval", po::value<double>(),
                                                                    "override output.frame_interval, s")(
      "overwrite", "replace an earlier run in the output directory")(
      "resume", po::value<std::string>(), "continue the run in this directory from its checkpoint.bin")(
      "branch", po::value<std::string>(),
      "start a new run (--out) from the checkpoint of the run in this directory, --set keys changed")(
      "quiet,q", "no progress line and no summary, errors only")(
      "log-interval", po::value<double>()->default_value(30.0),
      "seconds of wall time between progress log lines when stderr is not a terminal; 0 = none")(
      "list-keys", "print every scene key with its default, unit and meaning")(
      "list-keys-markdown", "the same as a Markdown table");
  return visible;
}

// What the command line asks for, checked for consistency before anything is read or written.
struct Invocation {
  bool resuming = false, branching = false, quiet = false;
  std::string scene_path;  // empty for --resume without a SCENE and for --branch until its parent is read
  std::string branch_parent;
  std::vector<std::string> overrides;  // --set, then --end-time and --frame-interval
  int threads = 0;
  polydem::RunOptions options;
};

// Fills `in` from the command line; an exit code when the process ends here (help, version, the key
// list, or a usage error, already printed).
std::optional<int> parse_command_line(int argc, char** argv, Invocation& in) {
  const po::options_description visible = visible_options();
  po::options_description hidden;
  hidden.add_options()("scene", po::value<std::string>());
  po::options_description all;
  all.add(visible).add(hidden);
  po::positional_options_description positional;
  positional.add("scene", 1);

  po::variables_map vm;
  try {
    po::store(po::command_line_parser(argc, argv).options(all).positional(positional).run(), vm);
    po::notify(vm);
  } catch (const po::error& e) {
    std::cerr << "polydem-solve: " << e.what() << " (see --help)\n";
    return kExitInput;
  }
  if (vm.count("help")) {
    std::cout << visible << "\n";
    return 0;
  }
  if (vm.count("version")) {
    std::cout << version_text() << "\n";
    return 0;
  }
  if (vm.count("list-keys") || vm.count("list-keys-markdown")) {
    polydem::print_scene_keys(std::cout, vm.count("list-keys-markdown") > 0);
    return 0;
  }
  in.resuming = vm.count("resume") > 0;
  in.branching = vm.count("branch") > 0;
  if (in.branching && (in.resuming || !vm.count("out"))) {
    std::cerr
        << "polydem-solve: --branch writes a new run: give it --out NEW_DIR, and not --resume (see --help)\n";
    return kExitInput;
  }
  if (!vm.count("scene") && !in.resuming && !in.branching) {
    std::cerr << "polydem-solve: no scene file given (see --help)\n";
    return kExitInput;
  }
  if (in.resuming && (vm.count("out") || vm.count("overwrite"))) {
    std::cerr << "polydem-solve: --resume continues in its own directory: --out and --overwrite do not apply"
              << " (see --help)\n";
    return kExitInput;
  }
  in.scene_path = vm.count("scene") ? vm["scene"].as<std::string>() : "";
  if (in.resuming && in.scene_path.empty() &&
      (vm.count("set") || vm.count("end-time") || vm.count("frame-interval"))) {
    std::cerr
        << "polydem-solve: --resume without a SCENE uses the overrides its checkpoint recorded; give the "
           "SCENE with --set to replace them (see --help)\n";
    return kExitInput;
  }
  if (in.branching) in.branch_parent = vm["branch"].as<std::string>();
  in.quiet = vm.count("quiet") > 0;
  if (vm.count("set")) in.overrides = vm["set"].as<std::vector<std::string>>();
  if (vm.count("end-time"))
    in.overrides.push_back("time.end_time=" + exact_text(vm["end-time"].as<double>()));
  if (vm.count("frame-interval"))
    in.overrides.push_back("output.frame_interval=" + exact_text(vm["frame-interval"].as<double>()));

  // TBB never runs more workers than the machine offers, so a larger request is recorded (run.json) as
  // what actually runs; a negative count has no meaning.
  in.threads = vm["threads"].as<int>();
  const int available = static_cast<int>(tbb::info::default_concurrency());
  if (in.threads < 0) {
    std::cerr << "polydem-solve: --threads " << in.threads << ": expected 0 (all " << available
              << " available cores) or a positive count (see --help)\n";
    return kExitInput;
  }
  if (in.threads > available) {
    if (!in.quiet)
      std::cerr << "polydem-solve: --threads " << in.threads << ": only " << available
                << " cores are available; using " << available << "\n";
    in.threads = available;
  }
  std::ostringstream command_line;
  for (int i = 0; i < argc; ++i) command_line << (i ? " " : "") << argv[i];

  polydem::RunOptions& options = in.options;
  options.output_directory = in.resuming       ? fs::path(vm["resume"].as<std::string>())
                             : vm.count("out") ? fs::path(vm["out"].as<std::string>())
                                               : fs::path("runs") / fs::path(in.scene_path).stem();
  options.overwrite = vm.count("overwrite") > 0;
  options.progress = !in.quiet && isatty(STDERR_FILENO);
  options.command_line = command_line.str();
  const double log_interval = vm["log-interval"].as<double>();
  if (!(log_interval >= 0.0) || !std::isfinite(log_interval)) {
    std::cerr << "polydem-solve: --log-interval " << exact_text(log_interval)
              << ": expected a number of seconds >= 0 (0: no log lines) (see --help)\n";
    return kExitInput;
  }
  options.log_interval = in.quiet || options.progress ? 0.0 : log_interval;
  return std::nullopt;
}

// The state a resumed run or a branch starts from; no checkpoint for a new run.
struct StartingState {
  std::optional<polydem::Checkpoint> checkpoint;
  fs::path checkpoint_file;
  fs::path branch_parent;
  polydem::BranchOrigin branch_origin;  // set by load_checked_scene for a branch
};

// Reads the checkpoint of --resume or --branch. A branch takes its parent's scene file and overrides,
// with its own --set on top; a resume without a SCENE those its checkpoint recorded.
StartingState find_starting_state(Invocation& in) {
  StartingState start;
  start.checkpoint_file = in.options.output_directory / polydem::contract::kCheckpointName;
  if (in.branching) {
    start.branch_parent = fs::absolute(in.branch_parent).lexically_normal();
    start.checkpoint_file = polydem::branch_source(start.branch_parent);
    std::error_code ec;
    if (fs::equivalent(in.options.output_directory, start.branch_parent, ec))
      throw polydem::InputError("--out " + in.options.output_directory.string() +
                                ": a branch writes a new run directory, not its parent's");
    start.checkpoint = polydem::read_checkpoint(start.checkpoint_file);
    const std::string& parent_scene = start.checkpoint->origin.scene_file;
    if (!in.scene_path.empty() && !fs::equivalent(in.scene_path, parent_scene, ec))
      throw polydem::InputError(in.scene_path + ": a branch runs its parent's scene file (" + parent_scene +
                                "); leave SCENE out and change keys with --set");
    in.scene_path = parent_scene;
    // The parent's overrides, then this branch's on top (a later --set of a key wins).
    std::vector<std::string> mine = std::move(in.overrides);
    in.overrides = start.checkpoint->origin.overrides;
    in.overrides.insert(in.overrides.end(), mine.begin(), mine.end());
  }
  if (in.resuming) {
    polydem::check_resumable(in.options.output_directory);
    if (!fs::exists(start.checkpoint_file))
      throw polydem::InputError(start.checkpoint_file.string() +
                                ": no checkpoint to resume from (the run stopped before it wrote one); "
                                "start the run again");
    start.checkpoint = polydem::read_checkpoint(start.checkpoint_file);
    if (in.scene_path.empty()) {
      in.scene_path = start.checkpoint->origin.scene_file;
      in.overrides = start.checkpoint->origin.overrides;
    }
  }
  in.options.scene_file = fs::absolute(in.scene_path).string();
  in.options.scene_overrides = in.overrides;
  return start;
}

// The scene, with a notice if loading takes long, and checked against the checkpoint it continues:
// a resume's must be of this scene and binary; a branch's may change only branchable keys.
polydem::Scene load_checked_scene(const Invocation& in, StartingState& start) {
  const auto load_start = std::chrono::steady_clock::now();
  SlowStepNotice loading("polydem-solve: loading " + in.scene_path +
                             " (a cluster template's mass properties or a large fill take seconds) ...\n",
                         std::chrono::milliseconds(1000), !in.quiet);
  polydem::Scene scene = polydem::load_scene(in.scene_path, in.overrides);
  if (loading.finish())
    std::cerr << "polydem-solve: scene loaded in "
              << std::chrono::duration<double>(std::chrono::steady_clock::now() - load_start).count()
              << " s\n";
  if (start.checkpoint && in.branching) {
    start.branch_origin =
        polydem::check_branch(*start.checkpoint, start.branch_parent, scene, start.checkpoint_file.string());
    polydem::adapt_to_branch(*start.checkpoint, scene);
    const polydem::CheckpointOrigin& o = start.checkpoint->origin;
    if (!in.quiet && o.binary_hash != polydem::binary_hash())
      std::cerr << "polydem-solve: the parent's checkpoint was written by another binary (hash "
                << o.binary_hash << ", git " << o.git_commit
                << "): the branch is a run of this one from the parent's state, the same as the parent "
                << "only where the arithmetic is (run.json records both)\n";
  } else if (start.checkpoint) {
    polydem::check_checkpoint(*start.checkpoint,
                              polydem::current_origin(scene, in.options.scene_file, in.overrides), scene,
                              start.checkpoint_file.string());
  }
  return scene;
}

// The run directory made ready: a new run's emptied (or refused), a branch's given its parent's frames;
// a resumed run's is left as it is. Points options at the state to start from.
void prepare_run_directory(Invocation& in, StartingState& start) {
  polydem::RunOptions& options = in.options;
  if (in.branching) {
    const std::vector<fs::path> frames = polydem::parent_frames(
        start.branch_origin.parent, static_cast<int>(start.checkpoint->run.frame_times.size()));
    polydem::prepare_output_directory(options.output_directory, options.overwrite);
    polydem::take_parent_frames(frames, options.output_directory);
    options.resume = &*start.checkpoint;
    options.branch = &start.branch_origin;
    if (!in.quiet) {
      std::cerr << "polydem-solve: branching " << start.branch_origin.parent.string()
                << " at t = " << start.checkpoint->world.time << " s (step " << start.checkpoint->world.step
                << ") into " << options.output_directory.string() << ", changed:";
      for (const std::string& c : start.branch_origin.changed) std::cerr << "\n  " << c;
      if (start.branch_origin.changed.empty()) std::cerr << " nothing";
      std::cerr << "\n";
    }
  } else if (start.checkpoint) {
    options.resume = &*start.checkpoint;
    if (!in.quiet)
      std::cerr << "polydem-solve: resuming " << options.output_directory.string()
                << " from its checkpoint at t = " << start.checkpoint->world.time << " s (step "
                << start.checkpoint->world.step << ")\n";
  } else {
    polydem::prepare_output_directory(options.output_directory, options.overwrite);
  }
}

void print_summary(const polydem::RunSummary& s, const polydem::Solver& solver) {
  const polydem::HopperMass& m = s.final_mass;
  std::cerr << "polydem-solve: " << s.steps << " steps in " << s.wall_seconds << " s ("
            << s.body_steps / s.wall_seconds << " particle-steps/s), " << s.frames << " frames\n"
            << "  mass in hopper " << polydem::ng_to_kg(m.in_hopper_ng) << " kg, discharged "
            << polydem::ng_to_kg(m.discharged_ng) << " kg (" << m.bodies_discharged << " bodies)\n";
  const polydem::PolyhedronWork& pairs = solver.polyhedron_pair_work();
  const polydem::PolyhedronWork& walls = solver.polyhedron_wall_work();
  if (pairs.plane_queries + walls.plane_queries > 0)
    std::cerr << "  polyhedra: " << pairs.plane_queries << " pair plane searches, " << pairs.touching
              << " touching, " << walls.plane_queries << " wall-triangle searches, " << walls.touching
              << " wall contacts\n";
  std::cerr << "  stage profile:\n" << solver.profile().table();
  std::cout << "state hash " << polydem::hash_hex(s.state_hash) << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  Invocation in;
  if (const std::optional<int> exit_code = parse_command_line(argc, argv, in)) return *exit_code;
  polydem::RunOptions& options = in.options;
  options.stop_signal = &g_stop_signal;
  std::signal(SIGXFSZ, SIG_IGN);

  try {
    StartingState start = find_starting_state(in);
    polydem::Scene scene = load_checked_scene(in, start);
    const std::size_t bodies = scene.bodies.size();
    if (!in.quiet) {
      for (const std::string& note : scene.notes) std::cerr << "polydem-solve: " << note << "\n";
    }
    polydem::Solver solver(std::move(scene), in.threads);
    // From here a signal must not kill the process between two files; before, nothing is on disk.
    install_signal_handlers();
    prepare_run_directory(in, start);
    if (!in.quiet) {
      std::cerr << "polydem-solve: " << in.scene_path << ": " << bodies
                << " bodies, dt = " << solver.scene().time_step << " s ("
                << solver.shortest_contact_time() / solver.scene().time_step
                << " steps per contact), end time " << solver.scene().end_time << " s, " << solver.threads()
                << " threads -> " << options.output_directory.string() << "\n";
    }
    const polydem::RunSummary s = polydem::run(solver, options, std::cerr);
    if (s.interrupted_by != 0) {
      std::cerr << "polydem-solve: interrupted by signal " << s.interrupted_by
                << " at t = " << solver.world().time << " s (step " << solver.world().step << "); "
                << s.frames << " frames and run.json (status \"interrupted\") are in "
                << options.output_directory.string() << "\n";
      return 128 + s.interrupted_by;
    }
    if (!in.quiet) print_summary(s, solver);
  } catch (const polydem::InputError& e) {
    std::cerr << "polydem-solve: error: " << e.what() << "\n";
    return kExitInput;
  } catch (const polydem::SimulationError& e) {
    std::cerr << "polydem-solve: simulation stopped: " << e.what() << "\n"
              << "  frames written so far are kept in " << options.output_directory.string() << "\n";
    return kExitSimulation;
  } catch (const polydem::OutputError& e) {
    std::cerr << "polydem-solve: error: " << e.what() << "\n"
              << "  the files already in " << options.output_directory.string() << " are whole\n";
    return kExitOutput;
  } catch (const std::filesystem::filesystem_error& e) {
    // The output directory cannot be made or read (permissions, a file in the way): bad --out.
    std::cerr << "polydem-solve: error: " << e.what() << "\n";
    return kExitInput;
  } catch (const std::exception& e) {
    std::cerr << "polydem-solve: internal error: " << e.what() << "\n";
    return kExitInternal;
  }
  return 0;
}
