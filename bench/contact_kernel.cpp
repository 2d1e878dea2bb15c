// bench-contact-kernel: cost per sphere-sphere pair and per body of one step in a dense block where
// every lattice neighbour touches (12 contacts per body, as in a compressed bed). No walls, no gravity,
// frictional contacts, so every stage but the wall phase does its full work.
#include <boost/program_options.hpp>
#include <chrono>
#include <cstdio>
#include <iostream>

#include "polydem/random.hpp"
#include "polydem/solver.hpp"

namespace po = boost::program_options;

int main(int argc, char** argv) {
  po::options_description desc("bench-contact-kernel [options]");
  desc.add_options()("help,h", "show this help")("threads,t", po::value<int>()->default_value(1),
                                                 "worker threads")(
      "side", po::value<int>()->default_value(12), "FCC cells per side (4 bodies each)")(
      "steps", po::value<int>()->default_value(2000), "steps to time");
  po::variables_map vm;
  po::store(po::parse_command_line(argc, argv, desc), vm);
  if (vm.count("help")) {
    std::cout << desc << "\n";
    return 0;
  }
  polydem::Scene s;
  s.source = "contact kernel bench";
  const double r = 0.0125;
  s.templates.push_back(polydem::make_sphere_template("sphere", r, 950.0));
  s.particle_particle = {
      .normal_stiffness = 1e5, .tangential_stiffness = 2.0 / 7.0 * 1e5, .restitution = 0.7, .friction = 0.3};
  s.particle_wall = s.particle_particle;
  s.gravity = polydem::Vec3::Zero();
  s.probe.floor_z = -1e9;
  s.probe.sink_z = -2e9;
  const int side = vm["side"].as<int>();
  // FCC with nearest-neighbour distance 0.999 d: 12 touching neighbours, overlap 25 um.
  const double a = 0.999 * 2.0 * r * std::sqrt(2.0);
  const polydem::Vec3 basis[4] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  polydem::SplitMix64 rng(3);
  for (int k = 0; k < side; ++k)
    for (int j = 0; j < side; ++j)
      for (int i = 0; i < side; ++i)
        for (const polydem::Vec3& b : basis) {
          polydem::BodyInit body;
          body.position = a * (polydem::Vec3(i, j, k) + b);
          body.velocity = polydem::three_draws<polydem::Vec3>([&] { return rng.uniform(-1e-3, 1e-3); });
          s.bodies.push_back(body);
        }
  polydem::Solver solver(s, vm["threads"].as<int>());
  const int steps = vm["steps"].as<int>();
  const auto start = std::chrono::steady_clock::now();
  for (int k = 0; k < steps; ++k) solver.step();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double n = static_cast<double>(solver.world().body_count());
  const double pairs = static_cast<double>(solver.world().contacts.sphere_sphere.size());
  const polydem::StageProfile& p = solver.profile();
  std::printf(
      "contact-kernel threads=%d bodies=%.0f pairs=%.0f steps=%d particle_steps_per_s=%.4g "
      "ns_per_body_step=%.1f "
      "ns_per_pair_sphere_sphere=%.2f ns_per_body_gather=%.2f\n",
      solver.threads(), n, pairs, steps, n * steps / seconds, 1e9 * seconds / (n * steps),
      1e9 * p.sphere_sphere / (pairs * steps), 1e9 * p.gather / (n * steps));
  std::printf("%s", p.table().c_str());
  return 0;
}
