// bench-stress-impact: every shape family thrown at a wall and at itself at 1, 3 and 10 m/s, in random
// orientations, with the study's contact law (e = 0.7, mu = 0.3) and elastic and frictionless (e = 1,
// mu = 0), where any energy gain shows plainly. Prints per case: impacts refused by the solver, NaN,
// tunnelled, the kinetic energy after / before (median and largest), and the deepest wall penetration
// as a fraction of the bounding radius, impacts not over within 0.2 s, and the seed of the largest ratio
// (stress::wall_impact / pair_impact with that seed reproduce it).
#include <algorithm>
#include <boost/program_options.hpp>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "impacts.hpp"

namespace po = boost::program_options;
using namespace polydem;

int main(int argc, char** argv) {
  po::options_description desc("bench-stress-impact [options]");
  desc.add_options()("help,h", "show this help")("shapes",
                                                 po::value<std::vector<std::string>>()->multitoken(),
                                                 "particles.shape values (default: the families)")(
      "impacts", po::value<int>()->default_value(20), "random orientations per case")(
      "speeds", po::value<std::vector<double>>()->multitoken(), "m/s (default 1 3 10)");
  po::variables_map vm;
  po::store(po::parse_command_line(argc, argv, desc), vm);
  if (vm.count("help")) {
    std::cout << desc << "\n";
    return 0;
  }
  const std::vector<std::string> shapes =
      vm.count("shapes") ? vm["shapes"].as<std::vector<std::string>>() : stress::families();
  const std::vector<double> speeds =
      vm.count("speeds") ? vm["speeds"].as<std::vector<double>>() : std::vector<double>{1.0, 3.0, 10.0};
  const int n = vm["impacts"].as<int>();
  std::printf("%-6s %-8s %-5s %6s %5s %7s %4s %4s %9s %9s %9s  %s\n", "shape", "law", "on", "v[m/s]", "n",
              "refused", "NaN", "tun", "E1/E0 med", "E1/E0 max", "gain>1e-3",
              "deepest/R  unfinished  seed of max");
  for (const std::string& name : shapes) {
    const stress::LoadedShape study = stress::load_shape(name);
    stress::LoadedShape elastic = study;
    for (ContactModel* m : {&elastic.particle_particle, &elastic.particle_wall})
      m->restitution = 1.0, m->friction = 0.0;
    for (const auto& [law, l] : {std::pair{"e0.7", &study},
                                 std::pair{"elastic", static_cast<const stress::LoadedShape*>(&elastic)}}) {
      for (const char* on : {"wall", "pair"}) {
        for (double v : speeds) {
          int refused = 0, nan = 0, tunnelled = 0, gains = 0, unfinished = 0;
          std::uint64_t seed_of_max = 0;
          double largest = -1.0;
          std::vector<double> ratio;
          double deepest = 0.0;
          std::string first_message;
          for (int k = 0; k < n; ++k) {
            const stress::ImpactResult r = std::string(on) == "wall" ? stress::wall_impact(*l, v, 1000 + k)
                                                                     : stress::pair_impact(*l, v, 1000 + k);
            refused += r.refused, nan += !r.finite, tunnelled += r.tunnelled, unfinished += r.unfinished;
            if (r.refused && first_message.empty()) first_message = r.message;
            if (!r.refused) {
              ratio.push_back(r.energy_ratio);
              gains += r.energy_ratio > 1.0 + 1e-3;
              if (r.energy_ratio > largest) largest = r.energy_ratio, seed_of_max = 1000 + k;
            }
            deepest = std::max(deepest, r.deepest);
          }
          std::sort(ratio.begin(), ratio.end());
          const double med = ratio.empty() ? 0.0 : ratio[ratio.size() / 2],
                       mx = ratio.empty() ? 0.0 : ratio.back();
          std::printf("%-6s %-8s %-5s %6.1f %5d %7d %4d %4d %9.4f %9.4f %9d  %9.3f %11d %12llu\n",
                      name.c_str(), law, on, v, n, refused, nan, tunnelled, med, mx, gains,
                      deepest / l->shape.bounding_radius, unfinished,
                      static_cast<unsigned long long>(seed_of_max));
          if (!first_message.empty()) std::printf("        first refusal: %s\n", first_message.c_str());
          std::fflush(stdout);
        }
      }
    }
  }
  return 0;
}
