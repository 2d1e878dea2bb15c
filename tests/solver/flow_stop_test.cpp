// The run driver's flow stop (Scene::stop, run.hpp): a run ends when the hopper is empty or when no body
// has been discharged for stop.idle_time while the bed's kinetic energy per kg and its fastest mean speed
// over the idle time are below their levels, never before the orifice is fully open plus stop.margin. Checked
// against an independent replay of the same scene step by step, which evaluates the criterion itself at every
// mass record, so the stop time is exact; and the run.json evidence is checked against that replay.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>

#include "polydem/output_contract.hpp"
#include "polydem/run.hpp"
#include "test_scenes.hpp"

namespace polydem {
namespace {

namespace fs = std::filesystem;

struct RunDir {
  explicit RunDir(const std::string& name)
      : path(fs::temp_directory_path() / ("polydem_flow_stop_" + name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(path);
  }
  ~RunDir() { fs::remove_all(path); }
  nlohmann::json run_json() const {
    std::ifstream in(path / contract::kRunJsonName);
    return nlohmann::json::parse(in);
  }
  fs::path path;
};

RunSummary run_in(const Scene& scene, const RunDir& dir) {
  Solver solver(scene, 1);
  prepare_output_directory(dir.path, false);
  RunOptions options;
  options.output_directory = dir.path;
  return run(solver, options, std::cerr);
}

// What the criterion says, evaluated here from the state at every mass record: the first time it holds.
struct Replay {
  double stop_time = -1.0;
  StopReason reason = StopReason::kEndTime;
  double last_discharge = 0.0;
  double kinetic_energy = 0.0;
  double kinetic_energy_max = 0.0;  // over [stop_time - idle_time, stop_time]
  double max_speed = 0.0;
  double mean_speed = 0.0;
};

Replay replay(const Scene& scene) {
  Solver solver(scene, 1);
  const World& w = solver.world();
  const auto mass_every = std::llround(scene.output.mass_interval / scene.time_step);
  const double earliest = scene.probe.gate_open_end + scene.stop.margin;
  Replay r;
  std::int64_t discharged = 0;
  std::vector<std::pair<double, double>> energies;  // (time, J/kg) at the records
  // Where each body in the hopper was at each snapshot (run.hpp: every idle time / 4 from the earliest
  // stop minus the idle time), by id.
  std::vector<std::pair<double, std::map<BodyId, Vec3>>> snapshots;
  const double every = scene.stop.idle_time / kSnapshotsPerIdle;
  int next = 0;
  while (w.time < scene.end_time - 0.5 * scene.time_step) {
    solver.step();
    if (w.step % mass_every != 0) continue;
    const HopperMass m = solver.hopper_mass();
    if (m.bodies_discharged > discharged) discharged = m.bodies_discharged, r.last_discharge = w.time;
    if (w.time < earliest - scene.stop.idle_time - 0.5 * scene.time_step) continue;
    double energy = 0.0, speed = 0.0;
    for (std::size_t i = 0; i < w.body_count(); ++i) {
      // Translation plus rotation; rotation-free spheres carry their spin in angular_velocity.
      energy += 0.5 * w.mass[i] * w.velocity[i].squaredNorm();
      energy += w.rotates[i] ? 0.5 * w.angular_velocity[i].dot(w.angular_momentum[i])
                             : 0.5 / w.inv_inertia[i].x() * w.angular_velocity[i].squaredNorm();
      if (!w.discharged[i]) speed = std::max(speed, w.velocity[i].norm());
    }
    const double per_kg = m.in_hopper_ng > 0 ? energy / ng_to_kg(m.in_hopper_ng) : 0.0;
    energies.emplace_back(w.time, per_kg);
    const double first = earliest - scene.stop.idle_time;
    if (w.time >= first + next * every - 0.5 * scene.time_step) {
      std::map<BodyId, Vec3> at;
      for (std::size_t i = 0; i < w.body_count(); ++i)
        if (!w.discharged[i]) at[w.id[i]] = w.position[i];
      snapshots.emplace_back(w.time, std::move(at));
      while (first + next * every <= w.time + 0.5 * scene.time_step) ++next;
    }
    if (w.time < earliest - 0.5 * scene.time_step) continue;
    // The newest snapshot at least the idle time old, and how far each body has gone since.
    double mean = std::numeric_limits<double>::infinity();
    for (auto s = snapshots.rbegin(); s != snapshots.rend(); ++s) {
      if (s->first > w.time - scene.stop.idle_time + 0.5 * scene.time_step) continue;
      double far = 0.0;
      for (std::size_t i = 0; i < w.body_count() && far < std::numeric_limits<double>::infinity(); ++i) {
        if (w.discharged[i]) continue;
        const auto then = s->second.find(w.id[i]);
        far = then == s->second.end() ? std::numeric_limits<double>::infinity()
                                      : std::max(far, (w.position[i] - then->second).norm());
      }
      mean = far / (w.time - s->first);
      break;
    }
    const bool empty = m.bodies_in_hopper == 0;
    const bool still = w.time - r.last_discharge >= scene.stop.idle_time - 0.5 * scene.time_step &&
                       per_kg <= scene.stop.kinetic_energy && mean <= scene.stop.max_speed;
    if (empty || still) {
      r.stop_time = w.time;
      r.reason = empty ? StopReason::kHopperEmpty : StopReason::kFlowStopped;
      r.kinetic_energy = per_kg;
      r.max_speed = speed;
      r.mean_speed = empty ? 0.0 : mean;
      for (const auto& [t, e] : energies) {
        if (t >= w.time - scene.stop.idle_time - 0.5 * scene.time_step)
          r.kinetic_energy_max = std::max(r.kinetic_energy_max, e);
      }
      return r;
    }
  }
  return r;
}

std::vector<std::string> clogged(double end_time) {
  return test::clogged_hopper_overrides(end_time);
}

TEST(FlowStop, AClosedOrificeStopsOnceTheBedIsStillAndNotBeforeTheMargin) {
  const Scene scene = test::design1(clogged(2.0));
  ASSERT_TRUE(scene.stop.enabled) << "the designs enable the stop";
  const Replay expected = replay(scene);
  ASSERT_EQ(expected.reason, StopReason::kFlowStopped);
  EXPECT_GE(expected.stop_time, scene.probe.gate_open_end + scene.stop.margin - 1e-9);
  EXPECT_LT(expected.stop_time, 1.5) << "a 1.5 kg bed is still well within a second of settling";

  RunDir dir("clogged");
  const RunSummary s = run_in(scene, dir);
  EXPECT_EQ(s.stop_reason, StopReason::kFlowStopped);
  EXPECT_EQ(s.stop_time, expected.stop_time);
  EXPECT_EQ(s.final_mass.bodies_discharged, 0);
  const nlohmann::json j = dir.run_json();
  EXPECT_EQ(j["status"], "finished");
  EXPECT_EQ(j["stop"]["reason"], "flow_stopped");
  EXPECT_EQ(j["stop"]["time_s"].get<double>(), expected.stop_time);
  EXPECT_EQ(j["simulated_time_s"].get<double>(), expected.stop_time);
  EXPECT_EQ(j["stop"]["evidence"]["kinetic_energy_j_per_kg"].get<double>(), expected.kinetic_energy);
  EXPECT_EQ(j["stop"]["evidence"]["fastest_body_m_per_s"].get<double>(), expected.max_speed);
  EXPECT_EQ(j["stop"]["evidence"]["fastest_mean_speed_m_per_s"].get<double>(), expected.mean_speed);
  EXPECT_LE(expected.mean_speed, scene.stop.max_speed);
  EXPECT_GE(j["stop"]["evidence"]["mean_speed_window_s"].get<double>(), scene.stop.idle_time - 1e-9);
  EXPECT_EQ(j["stop"]["evidence"]["kinetic_energy_max_over_idle_j_per_kg"].get<double>(),
            expected.kinetic_energy_max);
  EXPECT_GE(expected.kinetic_energy_max, expected.kinetic_energy);
  EXPECT_EQ(j["stop"]["earliest_s"].get<double>(), scene.probe.gate_open_end + scene.stop.margin);
  // The last frame and the last mass.csv row are at the stop, so postproc sees the residual there.
  const auto frames = j["frame_timeline"]["rows"];
  EXPECT_EQ(frames.back()[0].get<double>(), expected.stop_time);
  EXPECT_EQ(j["frames"].get<int>(), static_cast<int>(frames.size()));
  std::ifstream csv(dir.path / contract::kMassCsvName);
  std::string line, last;
  while (std::getline(csv, line)) last = line;
  EXPECT_NEAR(std::stod(last.substr(0, last.find(','))), expected.stop_time, 1e-9) << last;
}

TEST(FlowStop, AHopperThatEmptiesStopsWhenTheLastBodyLeaves) {
  // 0.3 kg of spheres in the 60-degree hopper with the full 6d orifice drain completely.
  const std::vector<std::string> o = {
      "fill.mass=0.3",   "hopper.gate_open_start=0.2", "hopper.gate_open_end=0.3", "stop.margin=0.1",
      "time.end_time=3", "output.frame_interval=0.1"};
  const Scene scene = load_scene(std::string(POLYDEM_SOURCE_DIR) + "/hoppers/design5.cfg", o);
  const Replay expected = replay(scene);
  ASSERT_EQ(expected.reason, StopReason::kHopperEmpty);
  RunDir dir("empty");
  const RunSummary s = run_in(scene, dir);
  EXPECT_EQ(s.stop_reason, StopReason::kHopperEmpty);
  EXPECT_EQ(s.stop_time, expected.stop_time);
  EXPECT_EQ(s.final_mass.bodies_in_hopper, 0);
  EXPECT_EQ(s.final_mass.in_hopper_ng, 0);
  EXPECT_EQ(s.last_discharge_time, expected.stop_time) << "empty at the record the last body left";
  EXPECT_EQ(dir.run_json()["stop"]["reason"], "hopper_empty");
}

TEST(FlowStop, DisabledOrNeverMetRunsToTheEndTime) {
  RunDir off("off");
  const RunSummary s = run_in(test::design1([] {
                                auto o = clogged(0.8);
                                o.push_back("stop.enabled=false");
                                return o;
                              }()),
                              off);
  EXPECT_EQ(s.stop_reason, StopReason::kEndTime);
  EXPECT_NEAR(s.stop_time, 0.8, 1e-9);
  EXPECT_EQ(off.run_json()["stop"]["reason"], "end_time");
  EXPECT_FALSE(off.run_json()["stop"].contains("evidence"));
  // A speed bound no bed meets: the run goes on to the end.
  RunDir strict("strict");
  auto o = clogged(0.8);
  o.push_back("stop.max_speed=0");
  EXPECT_EQ(run_in(test::design1(o), strict).stop_reason, StopReason::kEndTime);
}

// The mean speed the stop compares: distance from the snapshot over the time since, whatever the speed
// at the moment (a body rocking in place moves fast and goes nowhere), matched by id however the bodies
// were reordered, the discharged left out, and a body the snapshot does not know never counted as still.
TEST(FlowStop, TheMeanSpeedIsTheDistanceFromTheSnapshotOverTheTimeSince) {
  World w;
  w.id = {7, 3, 5};
  w.position = {Vec3(0, 0, 0.1), Vec3(0.1, 0, 0.1), Vec3(0.2, 0, 0.1)};
  w.velocity = {Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  w.discharged = {0, 0, 0};
  w.time = 2.0;
  const PositionSnapshot snap = position_snapshot(w);
  EXPECT_EQ(snap.ids, (std::vector<BodyId>{3, 5, 7})) << "ascending ids";
  EXPECT_EQ(snap.positions[0], Vec3(0.1, 0, 0.1));
  EXPECT_EQ(snap.time, 2.0);

  // 1.25 s later: body 3 has gone 2 mm, body 7 rocks at 10 mm/s but is back where it was.
  w.time = 3.25;
  w.position[1].z() -= 2e-3;
  w.velocity[0] = Vec3(0, 0, 1e-2);
  // Reordered, as a compaction would leave them.
  std::swap(w.id[0], w.id[2]);
  std::swap(w.position[0], w.position[2]);
  EXPECT_NEAR(fastest_mean_speed(w, snap), 2e-3 / 1.25, 1e-15);  // 0.1 - 2e-3 rounds at 1e-17 m
  // A discharged body does not count, however far it has gone.
  w.position[1].z() -= 0.5;
  w.discharged[1] = 1;
  EXPECT_EQ(fastest_mean_speed(w, snap), 0.0);
  // A body in the hopper that the snapshot does not hold: not still.
  w.id[1] = 11;
  w.discharged[1] = 0;
  EXPECT_EQ(fastest_mean_speed(w, snap), std::numeric_limits<double>::infinity());
  // No time since the snapshot: not still; no body in the hopper: nothing moves.
  w.id[1] = 3;
  w.time = snap.time;
  EXPECT_EQ(fastest_mean_speed(w, snap), std::numeric_limits<double>::infinity());
  w.discharged = {1, 1, 1};
  EXPECT_EQ(fastest_mean_speed(w, snap), 0.0);
}

TEST(FlowStop, TheBedIsRecordedWhenTheGateStartsToOpen) {
  RunDir dir("bed");
  const Scene scene = test::design1(clogged(0.4));
  const RunSummary s = run_in(scene, dir);
  ASSERT_TRUE(s.bed.taken);
  EXPECT_NEAR(s.bed.time, 0.35, scene.time_step);
  EXPECT_EQ(s.bed.bodies, scene.bodies.size());
  EXPECT_EQ(s.bed.bodies_waiting, 0u);
  // 193 spheres of 25 mm on the 0.4 x 0.2 m floor: about 1.3 layers, so the bed stands 1-3 d high.
  EXPECT_GT(s.bed.height, 0.025);
  EXPECT_LT(s.bed.height, 0.075);
  EXPECT_GE(s.bed.top, s.bed.height);
  // 0.35 s after the lattice was released the bed still moves; settled says so by the stated level.
  EXPECT_GT(s.bed.kinetic_energy, 0.0);
  EXPECT_EQ(s.bed.settled, s.bed.kinetic_energy <= scene.stop.kinetic_energy);
  const nlohmann::json j = dir.run_json();
  EXPECT_EQ(j["gate_opening"]["bed_height_m"].get<double>(), s.bed.height);
  EXPECT_EQ(j["gate_opening"]["bodies"].get<std::size_t>(), scene.bodies.size());
}

TEST(FlowStop, BedHeightIsTheNinetyNinthPercentileOfTheBodyTops) {
  // 100 spheres resting in a row on a floor and one far above: the height ignores the one.
  Scene s = test::sphere_scene();
  s.probe.floor_z = 0.0;
  s.probe.sink_z = -1.0;
  s.walls.push_back(test::plane_wall(Vec3::Zero(), Vec3::UnitZ(), 2.0));
  const double r = s.templates[0].radius;
  for (int i = 0; i < 100; ++i) test::add_sphere(s, Vec3(-1.5 + 0.03 * i, 0.0, r));
  test::add_sphere(s, Vec3(0.0, 0.5, 0.3));
  const Solver solver(s, 1);
  const BedRecord bed = measure_bed(solver);
  EXPECT_DOUBLE_EQ(bed.height, 2.0 * r);
  EXPECT_DOUBLE_EQ(bed.top, 0.3 + r);
  EXPECT_EQ(bed.bodies, 101u);
}

}  // namespace
}  // namespace polydem
