// bench-state-hashes: the final state hash of short design-1 runs of every shape, so a refactoring of the
// engine can be checked to leave the arithmetic bitwise unchanged (same hashes) or to change it only where
// intended. Not a benchmark of speed: it prints the hash, the step count and what the run went through
// (discharged and removed bodies, polyhedron contacts), one row per (scene, threads).
//
// The scenes are design 1 narrowed to a 0.2 x 0.1 m box with a 0.1 x 0.075 m orifice, so that 0.5 kg
// make a bed several layers deep (pair contacts, not only wall contacts; 3 kg of spheres, so that their
// loops are long enough to be split between threads); the gate opens from 0.1 to
// 0.15 s and the run ends at 0.3 s, so walls, the moving gate, discharge and removal at the sink are all
// exercised in seconds. `mixed` puts spheres, CLS2 clusters and PS2 polyhedra in one bed (every pair kind,
// including sphere-polyhedron and cluster-polyhedron).
#include <boost/program_options.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "polydem/error.hpp"
#include "polydem/run.hpp"
#include "polydem/scene_loader.hpp"
#include "polydem/solver.hpp"

namespace po = boost::program_options;

namespace {

using polydem::Scene;

const std::vector<std::string> kBox = {"fill.mass=0.5",
                                       "hopper.width=0.2",
                                       "hopper.depth=0.1",
                                       "hopper.orifice_width=0.1",
                                       "hopper.orifice_depth=0.075",
                                       "hopper.gate_open_start=0.1",
                                       "hopper.gate_open_end=0.15",
                                       "time.end_time=0.3"};

Scene design1(const std::vector<std::string>& extra) {
  std::vector<std::string> overrides = kBox;
  overrides.insert(overrides.end(), extra.begin(), extra.end());
  return polydem::load_scene(std::string(POLYDEM_SOURCE_DIR) + "/hoppers/design1.cfg", overrides);
}

// Spheres, CLS2 and PS2 (bounding radius 12.5 mm each, so the sphere lattice holds them all) taking turns
// on the sphere fill's sites; orientations from the PS2 fill; the smallest of the three time steps.
Scene mixed() {
  Scene s = design1({"particles.shape=sphere", "fill.mass=1.5"});
  const Scene c = design1({"particles.shape=cls2", "fill.mass=0.5"});
  const Scene p = design1({"particles.shape=ps2", "fill.mass=1.5"});
  s.templates.push_back(c.templates.at(0));
  s.templates.push_back(p.templates.at(0));
  s.time_step = std::min({s.time_step, c.time_step, p.time_step});
  for (std::size_t i = 0; i < s.bodies.size(); ++i) {
    s.bodies[i].template_index = static_cast<int>(i % 3);
    s.bodies[i].orientation = p.bodies[i % p.bodies.size()].orientation;
  }
  s.source = "mixed";
  return s;
}

Scene scene_named(const std::string& name) {
  static const std::map<std::string, std::vector<std::string>> named = {
      {"sphere", {"particles.shape=sphere", "fill.mass=3"}},
      {"cls1", {"particles.shape=cls1", "fill.mass=0.5"}},
      {"cls2", {"particles.shape=cls2", "fill.mass=0.5"}},
      {"cls3", {"particles.shape=cls3", "fill.mass=0.5"}},
      {"ps1", {"particles.shape=ps1", "fill.mass=0.5"}},
      {"ps2", {"particles.shape=ps2", "fill.mass=0.5"}},
      {"ps3", {"particles.shape=ps3", "fill.mass=0.5"}},
      {"ps3-cp1", {"particles.shape=ps3", "fill.mass=0.5", "polyhedra.contact_points=1"}},
      {"cls2-sum", {"particles.shape=cls2", "fill.mass=0.5", "particles.multi_contact=sum"}},
      {"ps2-sum", {"particles.shape=ps2", "fill.mass=0.5", "particles.multi_contact=sum"}},
      {"ps3-cundall", {"particles.shape=ps3", "fill.mass=0.5", "polyhedra.common_plane=cundall"}},
  };
  if (name == "mixed") return mixed();
  const auto it = named.find(name);
  if (it == named.end()) throw polydem::InputError("unknown scene '" + name + "' (see --help)");
  return design1(it->second);
}

}  // namespace

int main(int argc, char** argv) {
  po::options_description desc(
      "bench-state-hashes [options]\n\nPrints the final state hash of short design-1 runs (see the file "
      "header).\nScenes: sphere cls1 cls2 cls3 ps1 ps2 ps3 ps3-cp1 mixed cls2-sum ps2-sum ps3-cundall\n\n"
      "Options");
  desc.add_options()("help,h", "show this help")(
      "scenes", po::value<std::vector<std::string>>()->multitoken(), "scenes to run (default: all)")(
      "threads,t", po::value<std::vector<int>>()->multitoken(), "thread counts (default: 1 2)");
  po::variables_map vm;
  try {
    po::store(po::parse_command_line(argc, argv, desc), vm);
    po::notify(vm);
  } catch (const po::error& e) {
    std::cerr << "bench-state-hashes: " << e.what() << "\n";
    return 2;
  }
  if (vm.count("help")) {
    std::cout << desc << "\n";
    return 0;
  }
  std::vector<std::string> scenes = {"sphere", "cls1",    "cls2",  "cls3",     "ps1",     "ps2",
                                     "ps3",    "ps3-cp1", "mixed", "cls2-sum", "ps2-sum", "ps3-cundall"};
  if (vm.count("scenes")) scenes = vm["scenes"].as<std::vector<std::string>>();
  std::vector<int> threads = {1, 2};
  if (vm.count("threads")) threads = vm["threads"].as<std::vector<int>>();

  std::printf("%-12s %7s %8s %7s %10s %8s %12s %18s %8s\n", "scene", "threads", "steps", "bodies",
              "discharged", "removed", "poly_touch", "state_hash", "wall_s");
  try {
    for (const std::string& name : scenes) {
      const Scene scene = scene_named(name);
      for (int t : threads) {
        const auto start = std::chrono::steady_clock::now();
        polydem::Solver solver(scene, t);
        const std::int64_t steps = std::llround(scene.end_time / scene.time_step);
        while (solver.world().step < steps) solver.step();
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        const polydem::World& w = solver.world();
        std::printf("%-12s %7d %8lld %7zu %10lld %8lld %12lld %18s %8.1f\n", name.c_str(), t,
                    static_cast<long long>(w.step), w.body_count(),
                    static_cast<long long>(w.discharged_count), static_cast<long long>(w.removed_count),
                    static_cast<long long>(solver.polyhedron_pair_work().touching +
                                           solver.polyhedron_wall_work().touching),
                    polydem::hash_hex(solver.state_hash()).c_str(), seconds);
        std::fflush(stdout);
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "bench-state-hashes: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
