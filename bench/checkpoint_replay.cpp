// bench-checkpoint-replay: the cost of a real study state. Loads a run's checkpoint.bin (written by any
// polydem binary, in a checkpoint format this one reads), restores the solver at that state and takes a fixed
// number of steps with no output, then prints the time, the stage profile of those steps, the cost per
// touching contact of each pair kind, and the final state hash.
//
// Why: the cost that decides a study run's length is the one of its own bed (thousands of bodies in a
// 15 kg hopper, mid-discharge), which the small benchmark beds only approximate (a 1 kg bed has every
// body on the floor and over-weights wall contacts). And two binaries replaying the same checkpoint
// must end on the same state hash when a change is meant to leave the arithmetic alone: an exactness
// check on the study's own contacts, not only on the short runs of bench/state_hashes.sh.
//
// Unlike `polydem-solve --resume`, the binary that wrote the checkpoint is not checked (the replay is a
// measurement, it writes nothing); the scene still is (its input hash), and so is the state's fit to it.
#include <sys/resource.h>

#include <array>
#include <boost/program_options.hpp>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "polydem/checkpoint.hpp"
#include "polydem/error.hpp"
#include "polydem/output_contract.hpp"
#include "polydem/run.hpp"
#include "polydem/scene_loader.hpp"
#include "polydem/solver.hpp"

namespace po = boost::program_options;

namespace {

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

constexpr std::array<const char*, polydem::kPairKindCount> kKindNames = {
    "sphere_sphere", "cluster", "polyhedron_pair", "sphere_polyhedron", "sphere_wall", "polyhedron_wall"};

}  // namespace

int main(int argc, char** argv) {
  po::options_description desc(
      "bench-checkpoint-replay CHECKPOINT [options]\n\nRestores a run's checkpoint.bin and takes --steps "
      "steps without output; prints the time,\nthe stage profile of those steps, ns per touching contact "
      "per pair kind and the final state hash\n(see the file header). The scene is the one the checkpoint "
      "names, with its overrides.\n\nOptions");
  desc.add_options()("help,h", "show this help")("checkpoint", po::value<std::string>(),
                                                 "checkpoint.bin of a run (or the run directory)")(
      "steps,n", po::value<long long>()->default_value(2000), "steps to take")(
      "threads,t", po::value<int>()->default_value(1), "worker threads")(
      "scene", po::value<std::string>(),
      "scene file instead of the one the checkpoint names (same overrides; must give the same scene)");
  po::positional_options_description positional;
  positional.add("checkpoint", 1);
  po::variables_map vm;
  try {
    po::store(po::command_line_parser(argc, argv).options(desc).positional(positional).run(), vm);
    po::notify(vm);
  } catch (const po::error& e) {
    std::cerr << "bench-checkpoint-replay: " << e.what() << " (see --help)\n";
    return 2;
  }
  if (vm.count("help")) {
    std::cout << desc << "\n";
    return 0;
  }
  if (!vm.count("checkpoint")) {
    std::cerr << "bench-checkpoint-replay: expected a checkpoint file or run directory (see --help)\n";
    return 2;
  }
  const long long steps = vm["steps"].as<long long>();
  const int threads = vm["threads"].as<int>();
  if (steps < 1 || threads < 1) {
    std::cerr << "bench-checkpoint-replay: --steps and --threads must be at least 1\n";
    return 2;
  }
  try {
    std::filesystem::path file = vm["checkpoint"].as<std::string>();
    if (std::filesystem::is_directory(file)) file /= polydem::contract::kCheckpointName;
    polydem::Checkpoint checkpoint = polydem::read_checkpoint(file);
    const std::string scene_file =
        vm.count("scene") ? vm["scene"].as<std::string>() : checkpoint.origin.scene_file;
    polydem::Scene scene = polydem::load_scene(scene_file, checkpoint.origin.overrides);
    if (scene.input_hash != checkpoint.origin.scene_hash)
      throw polydem::InputError(file.string() + ": written for another scene than " + scene_file +
                                " with its overrides (the scene file or a shape or mesh file differs)");
    polydem::check_checkpoint_state(checkpoint, scene, file.string());
    const double t0 = checkpoint.world.time;
    const long long step0 = checkpoint.world.step;
    polydem::Solver solver(std::move(scene), threads);
    polydem::NeighbourTracker tracker;
    polydem::restore_checkpoint(solver, checkpoint, tracker);
    solver.profile() = polydem::StageProfile{};
    std::array<polydem::ContactWork, polydem::kPairKindCount> before{};
    for (int k = 0; k < polydem::kPairKindCount; ++k)
      before[k] = solver.work(static_cast<polydem::PairKind>(k));
    const std::size_t bodies = solver.world().body_count();

    const double cpu_start = cpu_seconds();
    const auto start = std::chrono::steady_clock::now();
    for (long long i = 0; i < steps; ++i) solver.step();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double cpu = cpu_seconds() - cpu_start;

    const polydem::StageProfile& prof = solver.profile();
    std::printf("checkpoint=%s t0=%.6g step0=%lld bodies=%zu steps=%lld threads=%d\n", file.c_str(), t0,
                step0, bodies, steps, threads);
    std::printf("wall_s=%.4f cpu_s=%.4f us_per_step=%.2f body_steps_per_cpu_s=%.4g\n", wall, cpu,
                1e6 * wall / static_cast<double>(steps), static_cast<double>(prof.body_steps) / cpu);
    std::printf("%-18s %12s %12s %12s %10s %10s %12s\n", "kind", "stage_s", "candidates", "touching",
                "points", "ns_touch", "searches");
    for (int k = 0; k < polydem::kPairKindCount; ++k) {
      const polydem::ContactWork& now = solver.work(static_cast<polydem::PairKind>(k));
      const long long touching = now.touching - before[k].touching;
      if (now.candidates == before[k].candidates) continue;
      const double stage = prof.*(polydem::pair_kinds()[k].profile);
      std::printf("%-18s %12.4f %12lld %12lld %10lld %10.1f %12lld\n", kKindNames[k], stage,
                  static_cast<long long>(now.candidates - before[k].candidates), touching,
                  static_cast<long long>(now.contact_points - before[k].contact_points),
                  touching > 0 ? 1e9 * stage / static_cast<double>(touching) : 0.0,
                  static_cast<long long>(now.plane_queries - before[k].plane_queries));
    }
    std::printf("profile\n%s", prof.table().c_str());
    std::printf("state_hash=%s t=%.9g\n", polydem::hash_hex(solver.state_hash()).c_str(),
                solver.world().time);
  } catch (const std::exception& e) {
    std::cerr << "bench-checkpoint-replay: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
