// bench-stress-stable-step: the largest stable time step of a small settled bed per shape family, found
// by bisection, against the solver's own judgement of a step (issue 10). Three numbers matter per shape:
// the step `time.dt = auto` chooses (t_c / 50, t_c the shortest contact duration the start-up check
// computes), the step beyond which that check refuses to start (t_c / kMinStepsPerContact), and the
// largest step at which the settled bed does not blow up. The check is right if it refuses every step
// that blows up, with margin: largest stable / refusal limit > 1. For steps beyond the largest stable one
// the table also says whether the running solver noticed (SimulationError: runaway speed, NaN, overlap
// guard) or the bed exploded silently.
#include <boost/program_options.hpp>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "stress_scenes.hpp"

namespace po = boost::program_options;
using namespace polydem;

namespace {

const char* verdict(const stress::Trial& t) {
  if (t.outcome.refused) return "refused";
  if (!t.outcome.finite) return "NaN,silent";
  if (t.blew_up) return "exploded,silent";
  return "stable";
}

}  // namespace

int main(int argc, char** argv) {
  po::options_description desc("bench-stress-stable-step [options]");
  desc.add_options()("help,h", "show this help")("shapes",
                                                 po::value<std::vector<std::string>>()->multitoken(),
                                                 "particles.shape values (default: the families)")(
      "side", po::value<int>()->default_value(3), "bodies per side of the bed")(
      "layers", po::value<int>()->default_value(3), "layers of the bed")(
      "settle", po::value<double>()->default_value(0.4), "s of settling at the auto step")(
      "trial", po::value<double>()->default_value(0.1), "s each trial step runs from the settled bed")(
      "set", po::value<std::vector<std::string>>()->multitoken(), "scene overrides for the particles")(
      "seed", po::value<std::uint64_t>()->default_value(1), "orientation seed");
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
  std::printf(
      "bed: %d x %d x %d bodies in a walled box, settled %.2f s at the auto step, each trial %.2f s; "
      "blow-up: SimulationError, NaN, or kinetic energy above M g R\n",
      side, side, layers, vm["settle"].as<double>(), vm["trial"].as<double>());
  std::printf("%-7s %11s %11s %11s %11s %8s %8s %10s %-16s %-16s\n", "shape", "t_c [s]", "auto [s]",
              "limit [s]", "stable [s]", "st/auto", "st/lim", "KE0 [J]", "at 1.02x", "at 2x");
  for (const std::string& name : shapes) {
    const stress::LoadedShape l = stress::load_shape(name, overrides);
    const Scene bed = stress::bed_scene(l, side, layers, vm["seed"].as<std::uint64_t>());
    const double tc = shortest_contact(bed).duration, limit = tc / kMinStepsPerContact;
    const stress::StabilityProbe p =
        stress::settle_bed(bed, vm["settle"].as<double>(), vm["trial"].as<double>());
    const auto [lo, hi] = stress::bisect_stable_step(p, l.auto_dt);
    const stress::Trial twice = stress::try_step(p, 2.0 * lo.dt);
    std::printf("%-7s %11.4g %11.4g %11.4g %11.4g %8.2f %8.2f %10.3g %-16s %-16s\n", name.c_str(), tc,
                l.auto_dt, limit, lo.dt, lo.dt / l.auto_dt, lo.dt / limit, p.settled_energy,
                hi.dt > 0 ? verdict(hi) : "none", verdict(twice));
    if (hi.dt > 0 && !hi.outcome.message.empty())
      std::printf("        first unstable: %s\n", hi.outcome.message.c_str());
    std::fflush(stdout);
  }
  return 0;
}
