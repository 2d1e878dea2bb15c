// bench-stress-scaling: particle-steps per second against body count and threads (issue 10). A block of
// side^3 bodies on a simple cubic lattice of spacing 0.999 d (spheres) or 0.999 edge (axis-aligned PS3
// cubes), so every body touches its six lattice neighbours from the first step, in a box, under gravity,
// at `time.dt = auto`. Each configuration is timed over `--steps` steps after `--warmup` steps, `--runs`
// times interleaved over thread counts; the median wall time gives particle-steps per second and the
// parallel efficiency (rate at T threads / (T x rate at 1 thread)). On a shared machine the figures are
// preliminary: the load average is printed with each row.
#include <algorithm>
#include <boost/program_options.hpp>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "../../tests/solver/polyhedron_scenes.hpp"
#include "stress_scenes.hpp"

namespace po = boost::program_options;
using namespace polydem;

namespace {

Scene block(const stress::LoadedShape& l, int side) {
  Scene s = stress::empty_scene(l, "scaling block");
  const bool cube = l.shape.kind == ShapeKind::kPolyhedron;
  const double a = 0.999 * (cube ? std::cbrt(l.shape.polyhedron->volume()) : 2.0 * l.shape.radius);
  stress::add_box(s, Vec3(-0.5 * a, -0.5 * a, 0.0), side * a, side * a * 1.2);
  const double lift = cube ? 0.4995 * a : l.shape.radius * 0.999;
  for (int k = 0; k < side; ++k) {
    for (int j = 0; j < side; ++j) {
      for (int i = 0; i < side; ++i) {
        const Vec3 p(i * a, j * a, lift + k * a);
        if (cube)
          test::add_polyhedron(s, 0, p);
        else
          stress::add_body(s, p, Quat::Identity());
      }
    }
  }
  return s;
}

double load_average() {
  std::ifstream f("/proc/loadavg");
  double x = 0.0;
  f >> x;
  return x;
}

}  // namespace

int main(int argc, char** argv) {
  po::options_description desc("bench-stress-scaling [options]");
  desc.add_options()("help,h", "show this help")(
      "shapes", po::value<std::vector<std::string>>()->multitoken(), "sphere and/or ps3 (default both)")(
      "sides", po::value<std::vector<int>>()->multitoken(),
      "block sides (default 10 13 16 20 25 32 40: 1k-64k)")("steps", po::value<int>()->default_value(50),
                                                            "timed steps")(
      "warmup", po::value<int>()->default_value(5), "untimed steps first")(
      "runs", po::value<int>()->default_value(5), "interleaved repetitions (median)");
  po::variables_map vm;
  po::store(po::parse_command_line(argc, argv, desc), vm);
  if (vm.count("help")) {
    std::cout << desc << "\n";
    return 0;
  }
  const std::vector<std::string> shapes = vm.count("shapes") ? vm["shapes"].as<std::vector<std::string>>()
                                                             : std::vector<std::string>{"sphere", "ps3"};
  const std::vector<int> sides =
      vm.count("sides") ? vm["sides"].as<std::vector<int>>() : std::vector<int>{10, 13, 16, 20, 25, 32, 40};
  const int steps = vm["steps"].as<int>(), warmup = vm["warmup"].as<int>(), runs = vm["runs"].as<int>();
  std::printf("%-7s %8s %14s %14s %8s %8s\n", "shape", "bodies", "1 thr [p-s/s]", "2 thr [p-s/s]", "eff",
              "load");
  for (const std::string& name : shapes) {
    const stress::LoadedShape l = stress::load_shape(name);
    for (int side : sides) {
      const Scene s = block(l, side);
      std::vector<double> t1, t2;
      for (int r = 0; r < runs; ++r) {
        for (int threads : {1, 2}) {
          Solver solver(s, threads);
          for (int k = 0; k < warmup; ++k) solver.step();
          const auto start = std::chrono::steady_clock::now();
          for (int k = 0; k < steps; ++k) solver.step();
          const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
          (threads == 1 ? t1 : t2).push_back(sec);
        }
      }
      std::sort(t1.begin(), t1.end());
      std::sort(t2.begin(), t2.end());
      const double n = static_cast<double>(s.bodies.size()) * steps;
      const double r1 = n / t1[t1.size() / 2], r2 = n / t2[t2.size() / 2];
      std::printf("%-7s %8zu %14.4g %14.4g %8.2f %8.2f\n", name.c_str(), s.bodies.size(), r1, r2,
                  r2 / (2.0 * r1), load_average());
      std::fflush(stdout);
    }
  }
  return 0;
}
