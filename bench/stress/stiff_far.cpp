// bench-stress-stiff-far: stiff contacts and far-from-origin coordinates (issue 10).
// Part 1: a small bed of each family at k_n = 1e5, 1e6, 1e7 N/m (particles and walls) with
// `time.dt = auto`, dropped and settled: refused or not, final kinetic energy against M g R, and the
// settled top height against k_n (the bed must compress less, never explode).
// Part 2: the same scenes moved by 1 km in x, y and z. Coordinates near 1 km carry an ulp of 1.1e-13 m,
// against overlaps of m g / k_n ~ 8e-7 m (k_n = 1e5) to 8e-9 m (1e7), so rounding enters the forces at
// 1e-7 to 1e-5 of their size; granular beds amplify any difference, so the positions at 0.01, 0.1 and
// the end are printed against the unmoved run. Part 3: the small design-1 hopper (1.5 kg of spheres,
// gate at 0.25-0.35 s) at the origin and moved by 1 km: the discharged mass at 0.5, 0.75 and 1 s, beside
// the difference that a different fill seed makes (the physical spread the shifted run must stay in).
#include <boost/program_options.hpp>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "stress_scenes.hpp"

namespace po = boost::program_options;
using namespace polydem;

namespace {

double discharged(const Solver& s) {
  return ng_to_kg(s.hopper_mass().discharged_ng);
}

}  // namespace

int main(int argc, char** argv) {
  po::options_description desc("bench-stress-stiff-far [options]");
  desc.add_options()("help,h", "show this help")("shapes",
                                                 po::value<std::vector<std::string>>()->multitoken(),
                                                 "particles.shape values (default: the families)")(
      "side", po::value<int>()->default_value(2), "bodies per side of the bed")(
      "layers", po::value<int>()->default_value(3), "layers")(
      "settle", po::value<double>()->default_value(0.3), "s simulated per bed")(
      "hopper", po::value<bool>()->default_value(true), "run part 3");
  po::variables_map vm;
  po::store(po::parse_command_line(argc, argv, desc), vm);
  if (vm.count("help")) {
    std::cout << desc << "\n";
    return 0;
  }
  const std::vector<std::string> shapes =
      vm.count("shapes") ? vm["shapes"].as<std::vector<std::string>>() : stress::families();
  const int side = vm["side"].as<int>(), layers = vm["layers"].as<int>();
  const double settle = vm["settle"].as<double>();
  const Vec3 km(1000.0, 1000.0, 1000.0);
  std::printf("bed %d x %d x %d, %.2f s; far: moved by (1, 1, 1) km\n", side, side, layers, settle);
  std::printf("%-7s %8s %11s %9s %11s %12s %13s %11s %11s %11s %11s\n", "shape", "k_n", "auto [s]", "outcome",
              "KE/MgR", "top [m]", "far outcome", "|dx| 0.01s", "|dx| 0.1s", "|dx| end", "dKE/KE end");
  for (const std::string& name : shapes) {
    for (double k : {1e5, 1e6, 1e7}) {
      const std::string ks = std::to_string(k);
      const stress::LoadedShape l =
          stress::load_shape(name, {"particles.stiffness=" + ks, "walls.stiffness=" + ks});
      const Scene bed = stress::bed_scene(l, side, layers, 5);
      Solver near(bed, 1), far(stress::shifted(bed, km), 1);
      double dx[3] = {0, 0, 0};
      bool refused_near = false, refused_far = false;
      const double marks[3] = {0.01, 0.1, settle};
      double t = 0.0;
      for (int m = 0; m < 3; ++m) {
        const double span = marks[m] - t;
        t = marks[m];
        refused_near = refused_near || stress::run_for(near, span).refused;
        refused_far = refused_far || stress::run_for(far, span).refused;
        dx[m] = stress::largest_displacement(near.world(), far.world(), km);
      }
      const double mgr = stress::total_mass(near.world()) * 9.81 * l.shape.bounding_radius;
      const double ke = near.kinetic_energy();
      std::printf("%-7s %8.0e %11.4g %9s %11.3g %12.9f %13s %11.3g %11.3g %11.3g %11.3g\n", name.c_str(), k,
                  l.auto_dt, refused_near ? "refused" : "ran", ke / mgr, stress::top_height(near.world()),
                  refused_far ? "refused" : "ran", dx[0], dx[1], dx[2],
                  std::abs(far.kinetic_energy() - ke) / ke);
      std::fflush(stdout);
    }
  }
  if (!vm["hopper"].as<bool>()) return 0;
  std::printf("\nsmall design-1 hopper, spheres: discharged mass [kg]\n%-22s %10s %10s %10s\n", "run",
              "0.5 s", "0.75 s", "1.0 s");
  struct Case {
    const char* label;
    Scene scene;
  };
  const Scene base = test::design1(test::small_hopper_overrides(1.0));
  std::vector<std::string> other_seed = test::small_hopper_overrides(1.0);
  other_seed.push_back("fill.seed=2");
  std::vector<Case> cases = {{"origin, seed 1", base},
                             {"moved 1 km, seed 1", stress::shifted(base, km)},
                             {"origin, seed 2", test::design1(other_seed)}};
  for (Case& c : cases) {
    Solver s(c.scene, 1);
    std::printf("%-22s", c.label);
    for (double mark : {0.5, 0.75, 1.0}) {
      while (s.world().time < mark - 0.5 * s.scene().time_step) s.step();
      std::printf(" %10.6f", discharged(s));
    }
    std::printf("   (of %.4f kg)\n", ng_to_kg(s.world().initial_mass_ng));
    std::fflush(stdout);
  }
  return 0;
}
