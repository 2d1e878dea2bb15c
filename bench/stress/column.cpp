// bench-stress-column: a tall column of each shape family (side x side bodies across, `layers` high, in
// a walled box) dropped from a loose lattice and left under gravity for `--end-time` seconds of
// simulated time (issue 10). A sound integrator shows no creep (the top of the settled column stays
// put), no explosion, and a kinetic energy that decays and stays down. Printed every `--every` seconds:
// the mean height of the top `side * side` body centres, the kinetic energy, the largest body speed;
// then the creep (top height change from `--settled` s to the end) and the largest kinetic energy after
// `--settled` s.
#include <algorithm>
#include <boost/program_options.hpp>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "stress_scenes.hpp"

namespace po = boost::program_options;
using namespace polydem;

namespace {

double top_layer_height(const World& w, int count) {
  std::vector<double> z(w.position.size());
  for (std::size_t i = 0; i < z.size(); ++i) z[i] = w.position[i].z();
  std::sort(z.begin(), z.end(), std::greater<>());
  double sum = 0.0;
  for (int k = 0; k < count; ++k) sum += z[k];
  return sum / count;
}

double fastest(const World& w) {
  double v = 0.0;
  for (const Vec3& x : w.velocity) v = std::max(v, x.norm());
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  po::options_description desc("bench-stress-column [options]");
  desc.add_options()("help,h", "show this help")("shapes",
                                                 po::value<std::vector<std::string>>()->multitoken(),
                                                 "particles.shape values (default: the families)")(
      "side", po::value<int>()->default_value(2), "bodies across")(
      "layers", po::value<int>()->default_value(10), "layers")(
      "end-time", po::value<double>()->default_value(10.0), "s simulated")(
      "settled", po::value<double>()->default_value(2.0), "s after which the column counts as settled")(
      "every", po::value<double>()->default_value(0.5), "s between printed rows")(
      "set", po::value<std::vector<std::string>>()->multitoken(), "scene overrides for the particles");
  po::variables_map vm;
  po::store(po::parse_command_line(argc, argv, desc), vm);
  if (vm.count("help")) {
    std::cout << desc << "\n";
    return 0;
  }
  const std::vector<std::string> shapes =
      vm.count("shapes") ? vm["shapes"].as<std::vector<std::string>>() : stress::families();
  const std::vector<std::string> overrides =
      vm.count("set") ? vm["set"].as<std::vector<std::string>>() : std::vector<std::string>{};
  const int side = vm["side"].as<int>(), layers = vm["layers"].as<int>();
  const double end = vm["end-time"].as<double>(), settled = vm["settled"].as<double>(),
               every = vm["every"].as<double>();
  for (const std::string& name : shapes) {
    const stress::LoadedShape l = stress::load_shape(name, overrides);
    Solver solver(stress::bed_scene(l, side, layers, 11, Vec3::Zero(), 1.2), 1);
    const double dt = l.auto_dt, m = stress::total_mass(solver.world()), g = 9.81;
    std::printf("%s: %d x %d x %d bodies, dt = %.4g s (auto), M = %.4g kg, M g R = %.3g J\n", name.c_str(),
                side, side, layers, dt, m, m * g * l.shape.bounding_radius);
    std::printf("%8s %14s %12s %12s\n", "t [s]", "top [m]", "KE [J]", "vmax [m/s]");
    double top_settled = 0.0, peak_after = 0.0;
    const auto per_row = std::llround(every / dt), rows = std::llround(end / every);
    try {
      for (long long r = 1; r <= rows; ++r) {
        for (long long k = 0; k < per_row; ++k) {
          solver.step();
          if (solver.world().time > settled + 0.5 * dt && k % 16 == 0)
            peak_after = std::max(peak_after, solver.kinetic_energy());
        }
        const double top = top_layer_height(solver.world(), side * side);
        if (std::abs(solver.world().time - settled) < 0.5 * dt) top_settled = top;
        std::printf("%8.3f %14.9f %12.4g %12.4g\n", solver.world().time, top, solver.kinetic_energy(),
                    fastest(solver.world()));
        std::fflush(stdout);
      }
      const double top_end = top_layer_height(solver.world(), side * side);
      std::printf(
          "%s: creep %.3g m (top at %.1f s to %.1f s, %.3g of R), peak KE after %.1f s %.3g J (%.3g of "
          "M g R), finite %d\n\n",
          name.c_str(), top_end - top_settled, settled, solver.world().time,
          (top_end - top_settled) / l.shape.bounding_radius, settled, peak_after,
          peak_after / (m * g * l.shape.bounding_radius), stress::state_finite(solver.world()));
    } catch (const SimulationError& e) {
      std::printf("%s: refused at t = %.4f s: %s\n\n", name.c_str(), solver.world().time, e.what());
    }
    std::fflush(stdout);
  }
  return 0;
}
