#include "polydem/run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include <unistd.h>

#include "polydem/atomic_file.hpp"
#include "polydem/checkpoint.hpp"
#include "polydem/error.hpp"
#include "polydem/frame_writer.hpp"
#include "polydem/output_contract.hpp"
#include "polydem/process_record.hpp"
#include "polydem/scene_loader.hpp"
#include "polydem/utc_time.hpp"

#ifndef POLYDEM_VERSION
#define POLYDEM_VERSION "unknown"
#endif
#ifndef POLYDEM_GIT_COMMIT
#define POLYDEM_GIT_COMMIT "unknown"
#endif

namespace polydem {

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

// The version of run.json's layout; readers (postproc's run_info) check it.
constexpr int kRunJsonVersion = 2;

// A file a run writes, or the temporary of one (NAME.tmp) that a killed run left behind.
bool is_run_file(const fs::path& p) {
  if (p.extension() == ".tmp") return is_run_file(p.stem());
  const std::string name = p.filename().string();
  auto starts = [&](std::string_view prefix) { return name.rfind(prefix, 0) == 0; };
  return name == contract::kPvdName || name == FrameWriter::kParticlesPvdName ||
         name == FrameWriter::kWallsPvdName || name == contract::kMassCsvName ||
         name == contract::kRunJsonName || name == contract::kCheckpointName ||
         name == contract::kFinalStateName ||
         ((starts(contract::kParticlesPrefix) || starts(contract::kWallsPrefix)) && p.extension() == ".vtu");
}

class MassRecord {
 public:
  void add(const Solver& solver) {
    const HopperMass m = solver.hopper_mass();
    char row[160];
    std::snprintf(row, sizeof row, "%.12g,%.15f,%.15f,%lld,%lld\n", solver.world().time,
                  ng_to_kg(m.in_hopper_ng), ng_to_kg(m.discharged_ng),
                  static_cast<long long>(m.bodies_in_hopper), static_cast<long long>(m.bodies_discharged));
    rows_ += row;
    last_step_ = solver.world().step;
  }
  std::int64_t last_step() const { return last_step_; }
  const std::string& rows() const { return rows_; }
  void restore(std::string rows, std::int64_t last_step) {
    rows_ = std::move(rows);
    last_step_ = last_step;
  }
  void save(const fs::path& dir) const {
    write_text_atomically(dir / contract::kMassCsvName, std::string(contract::kMassCsvHeader) + "\n" + rows_);
  }

 private:
  std::string rows_;
  std::int64_t last_step_ = -1;
};

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--";
  const long long s = std::llround(seconds);
  char buf[32];
  if (s >= 3600)
    std::snprintf(buf, sizeof buf, "%lldh%02lldm", s / 3600, (s / 60) % 60);
  else if (s >= 60)
    std::snprintf(buf, sizeof buf, "%lldm%02llds", s / 60, s % 60);
  else
    std::snprintf(buf, sizeof buf, "%llds", s);
  return buf;
}

// Who writes run.json: enough for a reader on the same machine to tell whether that process still runs.
// A pid alone is reused; the pid with the process's start time and the boot id is not.
Json process_json() {
  char host[256] = {};
  if (gethostname(host, sizeof host - 1) != 0) host[0] = '\0';
  return Json{{"pid", static_cast<long long>(getpid())},
              {"host", host},
              {"boot_id", first_line_of("/proc/sys/kernel/random/boot_id")},
              {"start_ticks", process_start_ticks("/proc/self/stat")}};
}

// A scene value typed as the key table says (numbers, integers, booleans, three-vectors); text, and values
// such as time.dt = auto or an empty optional key, stay strings (empty: null).
Json typed_value(const std::string& key, const std::string& text) {
  if (text.empty()) return nullptr;
  SceneValueType type = SceneValueType::kText;
  for (const SceneKey& k : scene_keys()) {
    if (k.name == key) type = k.type;
  }
  char* end = nullptr;
  switch (type) {
    case SceneValueType::kReal: {
      const double v = std::strtod(text.c_str(), &end);
      if (end == text.c_str() + text.size()) return v;
      break;
    }
    case SceneValueType::kInteger: {
      const long long v = std::strtoll(text.c_str(), &end, 10);
      if (end == text.c_str() + text.size()) return v;
      break;
    }
    case SceneValueType::kBool: {
      std::string t = text;
      std::transform(t.begin(), t.end(), t.begin(), [](unsigned char c) { return std::tolower(c); });
      if (t == "true" || t == "yes" || t == "on" || t == "1") return true;
      if (t == "false" || t == "no" || t == "off" || t == "0") return false;
      break;
    }
    case SceneValueType::kVector: {
      std::istringstream in(text);
      double x, y, z;
      if (in >> x >> y >> z) return Json::array({x, y, z});
      break;
    }
    case SceneValueType::kText:
      break;
  }
  return text;
}

Json work_json(const PolyhedronWork& work) {
  return Json{{"candidates", work.candidates},
              {"plane_queries", work.plane_queries},
              {"touching", work.touching},
              {"contact_points", work.contact_points}};
}

// What stays the same over a session of a run: written into every version of run.json.
struct Provenance {
  std::string binary_hash;
  std::string started_at;
  Json process;
  Json resumed;        // null, or how often and from where the run was resumed
  Json checkpoint;     // null, or the last checkpoint written (file, step, time)
  Json branched_from;  // null, or the run a branch started from (BranchOrigin)
};

struct StopState {
  bool stopped = false;
  double kinetic_energy = 0.0;      // J/kg at the stop
  double kinetic_energy_max = 0.0;  // J/kg, largest over the idle window before the stop
  double max_speed = 0.0;           // m/s, fastest body in the hopper at the stop
  double mean_speed = 0.0;          // m/s, the fastest mean speed over the window (fastest_mean_speed)
  double window = 0.0;              // s, the time since the snapshot it was measured from
};

void write_run_json(const fs::path& dir, const Solver& solver, const RunOptions& options, const RunSummary& s,
                    const Provenance& provenance, const StopState& stop, const std::string& status,
                    const std::string& error) {
  const Scene& scene = solver.scene();
  Json j;
  j["run_json_version"] = kRunJsonVersion;
  j["polydem_version"] = POLYDEM_VERSION;
  j["status"] = status;
  if (!error.empty()) j["error"] = error;
  j["updated_at_utc"] = utc_now();
  j["process"] = provenance.process;
  if (s.interrupted_by != 0) {
    j["interrupted"] = Json{{"signal", s.interrupted_by == SIGINT    ? "SIGINT"
                                       : s.interrupted_by == SIGTERM ? "SIGTERM"
                                                                     : "other"},
                            {"signal_number", s.interrupted_by}};
  }
  if (!provenance.resumed.is_null()) j["resumed"] = provenance.resumed;
  if (!provenance.branched_from.is_null()) j["branched_from"] = provenance.branched_from;
  if (!provenance.checkpoint.is_null()) j["checkpoint"] = provenance.checkpoint;
  j["scene_file"] = scene.source;
  j["command_line"] = options.command_line;
  j["provenance"] = Json{{"scene_files_and_meshes", scene.input_files},
                         {"input_hash", hash_hex(scene.input_hash)},
                         {"seed", scene.seed},
                         {"polydem_version", POLYDEM_VERSION},
                         {"git_commit", POLYDEM_GIT_COMMIT},
                         {"binary_hash", provenance.binary_hash},
                         {"started_at_utc", provenance.started_at}};
  j["threads"] = solver.threads();
  j["time_step_s"] = scene.time_step;
  j["shortest_contact_s"] = solver.shortest_contact_time();
  j["end_time_s"] = scene.end_time;
  j["steps"] = s.steps;
  j["simulated_time_s"] = solver.world().time;
  j["wall_seconds"] = s.wall_seconds;
  j["particle_steps_per_second"] = s.wall_seconds > 0 ? s.body_steps / s.wall_seconds : 0.0;
  j["state_hash"] = hash_hex(s.state_hash);
  j["bodies_initial"] = scene.bodies.size();
  // The batches that have entered so far (a run that fails at the gate, or ends before it, poured fewer
  // than its scene schedules), beside the schedule, so the two can be told apart.
  std::size_t poured = 0, scheduled = 0;
  for (std::size_t k = 0; k < scene.insertions.size(); ++k) {
    scheduled += scene.insertions[k].bodies.size();
    if (k < solver.world().next_insertion) poured += scene.insertions[k].bodies.size();
  }
  j["bodies_poured"] = poured;
  j["bodies_pour_scheduled"] = scheduled;
  j["bodies_final"] = solver.world().body_count();
  j["initial_mass_kg"] = ng_to_kg(solver.world().initial_mass_ng);
  j["mass_in_hopper_kg"] = ng_to_kg(s.final_mass.in_hopper_ng);
  j["discharged_mass_kg"] = ng_to_kg(s.final_mass.discharged_ng);
  j["frames"] = s.frames;
  Json timeline = Json::array();
  for (const FrameTiming& f : s.timeline)
    timeline.push_back(Json::array({f.time, f.wall_seconds, f.cpu_seconds, f.steps, f.body_steps, f.bodies}));
  j["frame_timeline"] =
      Json{{"columns", {"time_s", "wall_s", "cpu_s", "steps", "body_steps", "bodies"}}, {"rows", timeline}};
  if (s.bed.taken) {
    j["gate_opening"] = Json{{"time_s", s.bed.time},
                             {"bodies", s.bed.bodies},
                             {"bodies_waiting", s.bed.bodies_waiting},
                             {"bed_height_m", s.bed.height},
                             {"bed_top_m", s.bed.top},
                             {"kinetic_energy_j_per_kg", s.bed.kinetic_energy},
                             {"fastest_body_m_per_s", s.bed.max_speed},
                             {"settled", s.bed.settled}};
  }
  const StopCriterion& c = scene.stop;
  Json stop_json{{"enabled", c.enabled},
                 {"idle_time_s", c.idle_time},
                 {"kinetic_energy_j_per_kg", c.kinetic_energy},
                 {"max_speed_m_per_s", c.max_speed},
                 {"margin_s", c.margin},
                 {"earliest_s", scene.probe.gate_open_end + c.margin}};
  if (status != "running") {
    stop_json["reason"] = stop_reason_name(s.stop_reason);
    stop_json["time_s"] = s.stop_time;
    stop_json["last_discharge_s"] = s.last_discharge_time;
    if (stop.stopped) {
      stop_json["evidence"] = Json{{"kinetic_energy_j_per_kg", stop.kinetic_energy},
                                   {"kinetic_energy_max_over_idle_j_per_kg", stop.kinetic_energy_max},
                                   {"fastest_body_m_per_s", stop.max_speed},
                                   {"fastest_mean_speed_m_per_s", stop.mean_speed},
                                   {"mean_speed_window_s", stop.window},
                                   {"bodies_in_hopper", s.final_mass.bodies_in_hopper},
                                   {"mass_in_hopper_kg", ng_to_kg(s.final_mass.in_hopper_ng)}};
    }
  }
  j["stop"] = stop_json;
  j["profile_s"] = Json::parse(solver.profile().json());
  j["polyhedron_pairs"] = work_json(solver.polyhedron_pair_work());
  j["polyhedron_walls"] = work_json(solver.polyhedron_wall_work());
  Json values = Json::object();
  for (const auto& [key, value] : scene.resolved) values[key] = typed_value(key, value);
  j["scene"] = values;
  write_text_atomically(dir / contract::kRunJsonName, j.dump(2) + "\n");
}

// Kinetic energy per kilogram in the hopper and the fastest body in it.
struct Motion {
  double kinetic_energy = 0.0;  // J/kg
  double max_speed = 0.0;       // m/s
};

}  // namespace

PositionSnapshot position_snapshot(const World& world) {
  // By id: bodies are compacted and poured, so their order is not the ids'.
  std::vector<std::pair<BodyId, Vec3>> in_hopper;
  for (std::size_t i = 0; i < world.body_count(); ++i)
    if (!world.discharged[i]) in_hopper.emplace_back(world.id[i], world.position[i]);
  std::sort(in_hopper.begin(), in_hopper.end(),
            [](const auto& x, const auto& y) { return x.first < y.first; });
  PositionSnapshot snap;
  snap.time = world.time;
  for (const auto& [id, x] : in_hopper) {
    snap.ids.push_back(id);
    snap.positions.push_back(x);
  }
  return snap;
}

double fastest_mean_speed(const World& world, const PositionSnapshot& since) {
  const double elapsed = world.time - since.time;
  double farthest = 0.0;
  bool any = false;
  for (std::size_t i = 0; i < world.body_count(); ++i) {
    if (world.discharged[i]) continue;
    any = true;
    const auto at = std::lower_bound(since.ids.begin(), since.ids.end(), world.id[i]);
    if (at == since.ids.end() || *at != world.id[i]) return std::numeric_limits<double>::infinity();
    const Vec3& then = since.positions[static_cast<std::size_t>(at - since.ids.begin())];
    farthest = std::max(farthest, (world.position[i] - then).norm());
  }
  if (!any) return 0.0;
  return elapsed > 0.0 ? farthest / elapsed : std::numeric_limits<double>::infinity();
}

namespace {

Motion bed_motion(const Solver& solver) {
  const HopperMass m = solver.hopper_mass();
  const World& w = solver.world();
  Motion motion;
  const double mass = ng_to_kg(m.in_hopper_ng);
  motion.kinetic_energy = mass > 0.0 ? solver.kinetic_energy() / mass : 0.0;
  for (std::size_t i = 0; i < w.body_count(); ++i) {
    if (!w.discharged[i]) motion.max_speed = std::max(motion.max_speed, w.velocity[i].norm());
  }
  return motion;
}

}  // namespace

std::string hash_hex(std::uint64_t hash) {
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(hash));
  return buf;
}

std::string binary_hash() {
  static const std::string hash = [] {
    std::ifstream in("/proc/self/exe", std::ios::binary);
    if (!in) return std::string();
    std::uint64_t h = 0xcbf29ce484222325ULL;
    char buffer[1 << 16];
    while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
      for (std::streamsize k = 0; k < in.gcount(); ++k)
        h = (h ^ static_cast<unsigned char>(buffer[k])) * 0x100000001b3ULL;
    }
    return hash_hex(h);
  }();
  return hash;
}

std::string polydem_version() {
  return POLYDEM_VERSION;
}

std::string git_commit() {
  return POLYDEM_GIT_COMMIT;
}

void check_resumable(const fs::path& directory) {
  const fs::path file = directory / contract::kRunJsonName;
  std::ifstream in(file);
  if (!in) return;  // killed before its first run.json: the checkpoint alone says where it was
  Json j;
  try {
    j = Json::parse(in);
  } catch (const Json::exception& e) {
    throw InputError(file.string() + ": not valid JSON (" + e.what() +
                     "); cannot tell whether the run ended");
  }
  const std::string status = j.value("status", "");
  if (status == "finished")
    throw InputError(directory.string() + ": the run has finished (run.json); there is nothing to resume");
  if (status != "running" || !j.contains("process")) return;
  // Alive only if this machine, this boot, and the pid's start time is the writer's (a pid is reused).
  const Json mine = process_json();
  const Json& p = j["process"];
  if (p.value("host", "") != mine["host"] || p.value("boot_id", "") != mine["boot_id"]) return;
  const long long pid = p.value("pid", -1LL);
  const std::string ticks = pid > 0 ? process_start_ticks("/proc/" + std::to_string(pid) + "/stat") : "";
  if (!ticks.empty() && ticks == p.value("start_ticks", ""))
    throw InputError(directory.string() + ": the run is still running (pid " + std::to_string(pid) +
                     "); stop it first (SIGTERM writes a checkpoint)");
}

void prepare_output_directory(const fs::path& directory, bool overwrite) {
  if (fs::exists(directory)) {
    if (!fs::is_directory(directory))
      throw InputError(directory.string() + ": output path exists and is not a directory");
    std::vector<fs::path> earlier;
    for (const auto& entry : fs::directory_iterator(directory)) {
      if (is_run_file(entry.path())) earlier.push_back(entry.path());
    }
    if (!earlier.empty()) {
      if (!overwrite)
        throw InputError(directory.string() + ": holds an earlier run (" +
                         earlier.front().filename().string() +
                         ", ...); choose another --out or pass --overwrite");
      for (const fs::path& p : earlier) fs::remove(p);
    }
  }
  fs::create_directories(directory);
  // An existing directory may still refuse new files (permissions, a read-only mount): find out now,
  // as bad --out, rather than at the first frame.
  const fs::path probe = directory / ".polydem-write-test";
  try {
    write_text_atomically(probe, "");
  } catch (const OutputError& e) {
    throw InputError(directory.string() + ": output directory is not writable (" + e.what() + ")");
  }
  fs::remove(probe);
}

const char* stop_reason_name(StopReason reason) {
  switch (reason) {
    case StopReason::kEndTime:
      return "end_time";
    case StopReason::kFlowStopped:
      return "flow_stopped";
    case StopReason::kHopperEmpty:
      return "hopper_empty";
    case StopReason::kInterrupted:
      return "interrupted";
  }
  return "unknown";
}

BedRecord measure_bed(const Solver& solver) {
  const World& w = solver.world();
  const Scene& scene = solver.scene();
  BedRecord bed;
  bed.taken = true;
  bed.time = w.time;
  bed.bodies = w.body_count();
  for (std::size_t k = w.next_insertion; k < scene.insertions.size(); ++k)
    bed.bodies_waiting += scene.insertions[k].bodies.size();
  std::vector<double> tops;
  for (std::size_t i = 0; i < w.body_count(); ++i) {
    if (!w.discharged[i]) tops.push_back(w.position[i].z() + w.radius[i] - scene.probe.floor_z);
  }
  if (!tops.empty()) {
    std::sort(tops.begin(), tops.end());
    bed.top = tops.back();
    bed.height = tops[static_cast<std::size_t>(std::floor(0.99 * static_cast<double>(tops.size() - 1)))];
  }
  const Motion motion = bed_motion(solver);
  bed.kinetic_energy = motion.kinetic_energy;
  bed.max_speed = motion.max_speed;
  bed.settled = bed.kinetic_energy <= scene.stop.kinetic_energy;
  return bed;
}

namespace {

// One run of polydem-solve from t = 0, or from a checkpoint, to its stop. Besides the solver's own, its
// state is what a checkpoint carries as RunBookkeeping (the frames and mass rows so far, the clocks, the
// discharge and flow-stop bookkeeping, the provenance), and its members are the phases of a run: the
// restore, the loop over steps, the records made at frame and mass steps, the checkpoints and the ends
// (finished, interrupted, failed).
class RunDriver {
 public:
  RunDriver(Solver& solver, const RunOptions& options, std::ostream& log)
      : solver_(solver),
        options_(options),
        log_(log),
        scene_(solver.scene()),
        criterion_(scene_.stop),
        dir_(options.output_directory),
        total_steps_(std::llround(scene_.end_time / scene_.time_step)),
        frame_every_(
            std::max<std::int64_t>(1, std::llround(scene_.output.frame_interval / scene_.time_step))),
        mass_every_(std::max<std::int64_t>(1, std::llround(scene_.output.mass_interval / scene_.time_step))),
        slack_(0.5 * scene_.time_step),
        earliest_stop_(scene_.probe.gate_open_end + criterion_.margin),
        snapshot_every_(criterion_.idle_time / kSnapshotsPerIdle),
        frames_(dir_),
        provenance_{binary_hash(), utc_now(), process_json(), nullptr, nullptr, nullptr},
        start_(clock::now()),
        last_progress_(start_),
        next_snapshot_(earliest_stop_ - criterion_.idle_time) {
    if (options.resume != nullptr)
      restore(*options.resume);
    else
      neighbours_.observe(solver_);
    cpu_start_ = std::clock();
    origin_ = current_origin(scene_, options.scene_file, options.scene_overrides);
    last_checkpoint_ = start_;
    last_log_ = start_;
    last_log_step_ = solver_.world().step;
  }

  RunSummary run();

 private:
  using clock = std::chrono::steady_clock;

  void restore(Checkpoint& checkpoint);
  bool flow_has_stopped();
  void report_progress();
  void log_line(clock::time_point now);
  std::string encode_state();
  void save_checkpoint();
  void write_frame();
  void write_running() {
    write_run_json(dir_, solver_, options_, summary_, provenance_, stop_, "running", "");
  }
  void summarize_end();
  void finish(const std::string& status, const std::string& error);
  void record_output_failure(const OutputError& e);
  bool stop_requested() const { return options_.stop_signal != nullptr && *options_.stop_signal != 0; }
  double elapsed() const {
    return prior_wall_ + std::chrono::duration<double>(clock::now() - start_).count();
  }
  // Processor time is what a speed figure needs on a shared machine: wall time also counts the time
  // other processes had the cores.
  double cpu() const { return prior_cpu_ + static_cast<double>(std::clock() - cpu_start_) / CLOCKS_PER_SEC; }

  Solver& solver_;
  const RunOptions& options_;
  std::ostream& log_;
  const Scene& scene_;
  const StopCriterion& criterion_;
  const fs::path& dir_;
  const std::int64_t total_steps_, frame_every_, mass_every_;
  // Half a step of slack on every time comparison, so t = k dt lands on the side it is meant to.
  const double slack_;
  const double earliest_stop_;
  const double snapshot_every_;

  FrameWriter frames_;
  MassRecord mass_;
  RunSummary summary_;
  StopState stop_;
  Provenance provenance_;
  const clock::time_point start_;
  clock::time_point last_progress_;
  std::int64_t discharged_so_far_ = 0;
  std::deque<std::pair<double, double>> idle_energy_;  // (time, J/kg) over the last idle_time
  // The mean speeds' references: from the earliest stop minus the idle time, every idle time / 4; the
  // oldest kept is the newest that is at least the idle time old.
  std::deque<PositionSnapshot> snapshots_;
  double next_snapshot_;
  std::int64_t last_frame_step_ = -1;
  // Where the neighbour lists were last built, which a checkpoint must hold (checkpoint.hpp).
  NeighbourTracker neighbours_;
  // A resumed run continues every count and clock of the session that wrote its checkpoint.
  double prior_wall_ = 0.0, prior_cpu_ = 0.0;
  std::int64_t resumes_ = 0;
  std::vector<double> resumed_frames_;
  std::clock_t cpu_start_ = 0;
  // Checkpoints every output.checkpoint_interval s of wall time (0: none) and at a stop request.
  CheckpointOrigin origin_;
  clock::time_point last_checkpoint_;
  std::int64_t checkpoint_step_ = -1;
  // The log line's last time and step, for its rate over the last interval.
  clock::time_point last_log_;
  std::int64_t last_log_step_ = 0;
};

void RunDriver::restore(Checkpoint& checkpoint) {
  RunBookkeeping& r = checkpoint.run;
  restore_checkpoint(solver_, checkpoint, neighbours_);
  resumed_frames_ = std::move(r.frame_times);
  last_frame_step_ = r.last_frame_step;
  mass_.restore(std::move(r.mass_rows), r.mass_last_step);
  summary_.steps = r.steps;
  summary_.body_steps = r.body_steps;
  summary_.last_discharge_time = r.last_discharge_time;
  summary_.bed = r.bed;
  summary_.timeline = std::move(r.timeline);
  discharged_so_far_ = r.discharged_so_far;
  idle_energy_.assign(r.idle_energy.begin(), r.idle_energy.end());
  snapshots_.assign(std::make_move_iterator(r.position_snapshots.begin()),
                    std::make_move_iterator(r.position_snapshots.end()));
  next_snapshot_ = r.next_snapshot_time;
  prior_wall_ = r.wall_seconds;
  prior_cpu_ = r.cpu_seconds;
  if (options_.branch == nullptr) {
    provenance_.started_at = r.started_at_utc;
    if (!r.branched_from.empty()) provenance_.branched_from = Json::parse(r.branched_from);
    resumes_ = r.resumes + 1;
    provenance_.resumed = Json{{"count", resumes_},
                               {"from_step", solver_.world().step},
                               {"from_simulated_time_s", solver_.world().time},
                               {"at_utc", utc_now()}};
  } else {
    // A new run: its own start and resume count; the parent's clocks carry on in the timeline.
    const BranchOrigin& b = *options_.branch;
    provenance_.branched_from = Json{{"run", b.parent.string()},
                                     {"step", b.step},
                                     {"simulated_time_s", b.time},
                                     {"scene_file", b.parent_scene_file},
                                     {"overrides", b.parent_overrides},
                                     {"binary_hash", b.parent_binary_hash},
                                     {"started_at_utc", r.started_at_utc},
                                     {"cpu_seconds", b.parent_cpu_seconds},
                                     {"wall_seconds", b.parent_wall_seconds},
                                     {"changed", b.changed}};
  }
}

// The state with the driver's bookkeeping, in the checkpoint format.
std::string RunDriver::encode_state() {
  RunBookkeeping r;
  r.frame_times = frames_.times();
  r.last_frame_step = last_frame_step_;
  r.mass_rows = mass_.rows();
  r.mass_last_step = mass_.last_step();
  r.steps = summary_.steps;
  r.body_steps = summary_.body_steps;
  r.wall_seconds = elapsed();
  r.cpu_seconds = cpu();
  r.last_discharge_time = summary_.last_discharge_time;
  r.discharged_so_far = discharged_so_far_;
  r.idle_energy.assign(idle_energy_.begin(), idle_energy_.end());
  r.position_snapshots.assign(snapshots_.begin(), snapshots_.end());
  r.next_snapshot_time = next_snapshot_;
  r.bed = summary_.bed;
  r.timeline = summary_.timeline;
  r.started_at_utc = provenance_.started_at;
  r.branched_from = provenance_.branched_from.is_null() ? std::string() : provenance_.branched_from.dump();
  r.resumes = resumes_;
  return encode_checkpoint(origin_, solver_, neighbours_.basis(), r);
}

void RunDriver::save_checkpoint() {
  StageTimer t(solver_.profile().output);
  write_checkpoint(dir_ / contract::kCheckpointName, encode_state());
  last_checkpoint_ = clock::now();
  checkpoint_step_ = solver_.world().step;
  provenance_.checkpoint = Json{{"file", contract::kCheckpointName},
                                {"step", checkpoint_step_},
                                {"simulated_time_s", solver_.world().time},
                                {"written_at_utc", utc_now()}};
}

void RunDriver::write_frame() {
  StageTimer t(solver_.profile().output);
  frames_.write(solver_);
  last_frame_step_ = solver_.world().step;
  mass_.save(dir_);
  summary_.wall_seconds = elapsed();
  summary_.frames = frames_.frames_written();
  summary_.timeline.push_back(FrameTiming{solver_.world().time, summary_.wall_seconds, cpu(), summary_.steps,
                                          summary_.body_steps, solver_.world().body_count()});
  write_running();
}

// The summary's figures of where the run stands, for the last run.json of a run that ends here.
void RunDriver::summarize_end() {
  summary_.wall_seconds = elapsed();
  summary_.frames = frames_.frames_written();
  summary_.final_mass = solver_.hopper_mass();
  summary_.stop_time = solver_.world().time;
}

void RunDriver::finish(const std::string& status, const std::string& error) {
  summarize_end();
  summary_.state_hash = solver_.state_hash();
  if (mass_.last_step() != solver_.world().step) mass_.add(solver_);
  mass_.save(dir_);
  write_run_json(dir_, solver_, options_, summary_, provenance_, stop_, status, error);
}

// After a failed write the disk may be full: record the failure in run.json if it still fits (it is
// small and rewritten in place), else the previous run.json, "running", stays; neither says finished.
void RunDriver::record_output_failure(const OutputError& e) {
  summarize_end();
  try {
    write_run_json(dir_, solver_, options_, summary_, provenance_, stop_, "failed", e.what());
  } catch (const OutputError&) {
  }
}

// The log line for runs whose stderr is not a terminal, with the rate over the last interval, which
// follows a run whose cost per step changes (the bed emptying) better than the mean since the start.
void RunDriver::log_line(clock::time_point now) {
  const double seconds = std::chrono::duration<double>(now - last_log_).count();
  const double rate = static_cast<double>(solver_.world().step - last_log_step_) / seconds;
  last_log_ = now;
  last_log_step_ = solver_.world().step;
  const HopperMass m = solver_.hopper_mass();
  char line[240];
  std::snprintf(line, sizeof line,
                "polydem-solve: t = %.4f / %.4f s | step %lld | %.0f steps/s | %zu bodies | in hopper "
                "%.3f kg | elapsed %s | end time in %s at this rate\n",
                solver_.world().time, scene_.end_time, static_cast<long long>(solver_.world().step), rate,
                solver_.world().body_count(), ng_to_kg(m.in_hopper_ng), format_duration(elapsed()).c_str(),
                format_duration(static_cast<double>(total_steps_ - solver_.world().step) / rate).c_str());
  log_ << line << std::flush;
}

// The progress line on a terminal (rewritten in place every 0.5 s), else a log line every
// options.log_interval s.
void RunDriver::report_progress() {
  const auto now = clock::now();
  if (options_.progress && now - last_progress_ > std::chrono::milliseconds(500)) {
    last_progress_ = now;
    const double rate = static_cast<double>(summary_.steps) / elapsed();
    const HopperMass m = solver_.hopper_mass();
    char line[200];
    std::snprintf(line, sizeof line,
                  "\r  t = %7.3f / %.3f s | %8.0f steps/s | %6zu bodies | in hopper %7.3f kg | end in %-8s",
                  solver_.world().time, scene_.end_time, rate, solver_.world().body_count(),
                  ng_to_kg(m.in_hopper_ng),
                  format_duration((total_steps_ - solver_.world().step) / rate).c_str());
    log_ << line << std::flush;
  } else if (!options_.progress &&
             std::chrono::duration<double>(now - last_log_).count() >= options_.log_interval) {
    log_line(now);
  }
}

// At each mass record: the discharge clock, and whether the run may end here.
bool RunDriver::flow_has_stopped() {
  const HopperMass m = solver_.hopper_mass();
  const double t = solver_.world().time;
  if (m.bodies_discharged > discharged_so_far_) {
    discharged_so_far_ = m.bodies_discharged;
    summary_.last_discharge_time = t;
  }
  if (!criterion_.enabled || t < earliest_stop_ - criterion_.idle_time - slack_) return false;
  const Motion motion = bed_motion(solver_);
  idle_energy_.emplace_back(t, motion.kinetic_energy);
  while (idle_energy_.front().first < t - criterion_.idle_time - slack_) idle_energy_.pop_front();
  if (t >= next_snapshot_ - slack_) {
    snapshots_.push_back(position_snapshot(solver_.world()));
    while (next_snapshot_ <= t + slack_) next_snapshot_ += snapshot_every_;
  }
  while (snapshots_.size() >= 2 && snapshots_[1].time <= t - criterion_.idle_time + slack_)
    snapshots_.pop_front();
  if (t < earliest_stop_ - slack_) return false;
  const bool empty = m.bodies_in_hopper == 0;
  // The snapshot at least the idle time old, if there is one yet; measured only when the rest holds.
  const bool aged = !snapshots_.empty() && snapshots_.front().time <= t - criterion_.idle_time + slack_;
  double mean_speed = std::numeric_limits<double>::infinity();
  const bool quiet = t - summary_.last_discharge_time >= criterion_.idle_time - slack_ &&
                     motion.kinetic_energy <= criterion_.kinetic_energy;
  if (empty)
    mean_speed = 0.0;
  else if (quiet && aged)
    mean_speed = fastest_mean_speed(solver_.world(), snapshots_.front());
  const bool still = quiet && mean_speed <= criterion_.max_speed;
  if (!empty && !still) return false;
  summary_.stop_reason = empty ? StopReason::kHopperEmpty : StopReason::kFlowStopped;
  stop_.stopped = true;
  stop_.kinetic_energy = motion.kinetic_energy;
  stop_.max_speed = motion.max_speed;
  stop_.mean_speed = mean_speed;
  stop_.window = aged ? t - snapshots_.front().time : 0.0;
  for (const auto& [time, energy] : idle_energy_)
    stop_.kinetic_energy_max = std::max(stop_.kinetic_energy_max, energy);
  return true;
}

RunSummary RunDriver::run() {
  try {
    if (options_.resume != nullptr) {
      // The collections and mass.csv as they were at the checkpoint; what the stopped run wrote after it
      // is written again, bit for bit, as the run gets there.
      frames_.resume(std::move(resumed_frames_));
      summary_.frames = frames_.frames_written();
      mass_.save(dir_);
      write_running();
    } else {
      write_running();
      mass_.add(solver_);
      write_frame();
    }
    while (solver_.world().step < total_steps_ && !stop_requested()) {
      summary_.body_steps += static_cast<double>(solver_.world().body_count());
      solver_.step();
      neighbours_.observe(solver_);
      ++summary_.steps;
      const std::int64_t k = solver_.world().step;
      if (!summary_.bed.taken && solver_.world().time >= scene_.probe.gate_open_start - slack_) {
        summary_.bed = measure_bed(solver_);
        if (!summary_.bed.settled && options_.progress) log_ << "\n";
        if (!summary_.bed.settled)
          log_ << "warning: the bed still moves when the gate starts to open (t = " << summary_.bed.time
               << " s): kinetic energy " << summary_.bed.kinetic_energy
               << " J/kg > stop.kinetic_energy = " << criterion_.kinetic_energy << " J/kg\n";
      }
      bool stopping = false;
      if (k % mass_every_ == 0 || k % frame_every_ == 0) {
        StageTimer t(solver_.profile().output);
        mass_.add(solver_);
        stopping = flow_has_stopped();
      }
      if (k % frame_every_ == 0 || k == total_steps_ || stopping) write_frame();
      if (stopping) break;
      if ((k & 255) == 0 && scene_.output.checkpoint_interval > 0.0 &&
          std::chrono::duration<double>(clock::now() - last_checkpoint_).count() >=
              scene_.output.checkpoint_interval) {
        save_checkpoint();
        write_running();
      }
      if ((k & 255) == 0 && (options_.progress || options_.log_interval > 0.0)) report_progress();
    }
    if (options_.progress) log_ << "\r" << std::string(110, ' ') << "\r";
    if (stop_requested() && solver_.world().step < total_steps_ && !stop_.stopped) {
      // Stopped at a step boundary by a signal: the checkpoint (its bookkeeping holds only the regular
      // frames and mass rows, so a resumed run writes the series of an uninterrupted one), the frame of
      // this state, then (in finish) the mass row and run.json, which never points at a checkpoint that is
      // not yet whole.
      summary_.interrupted_by = *options_.stop_signal;
      summary_.stop_reason = StopReason::kInterrupted;
      if (checkpoint_step_ != solver_.world().step) save_checkpoint();
      if (last_frame_step_ != solver_.world().step) write_frame();
      finish("interrupted", "");
      return summary_;
    }
    // A finished run keeps its last state for --branch (final_state.bin: the frames and mass rows
    // written so far, the stop's own frame among them; finish may still add a last mass row, which a
    // branch then writes again on its own schedule). It cannot be resumed: its checkpoint goes, after
    // run.json says "finished" (a kill in between leaves a checkpoint that --resume refuses to use).
    {
      StageTimer t(solver_.profile().output);
      write_checkpoint(dir_ / contract::kFinalStateName, encode_state());
    }
    provenance_.checkpoint = nullptr;
    finish("finished", "");
    std::error_code ignored;
    fs::remove(dir_ / contract::kCheckpointName, ignored);
  } catch (const SimulationError& e) {
    if (options_.progress) log_ << "\n";
    finish("failed", e.what());
    throw;
  } catch (const OutputError& e) {
    if (options_.progress) log_ << "\n";
    record_output_failure(e);
    throw;
  }
  return summary_;
}

}  // namespace

RunSummary run(Solver& solver, const RunOptions& options, std::ostream& log) {
  return RunDriver(solver, options, log).run();
}

}  // namespace polydem
