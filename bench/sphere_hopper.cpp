// bench-sphere-hopper: particle-steps per second of the design-1 fill (settle + discharge) in the engine
// alone: no frames, no mass record, as the peer decks run without dumps. Any scene override applies, so
// --set particles.shape=cls1 times the cluster fill.
// Prints one machine-readable line, the stage profile and the cost per pair evaluation.
#include <sys/resource.h>

#include <boost/program_options.hpp>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>

#include "polydem/error.hpp"
#include "polydem/scene_loader.hpp"
#include "polydem/solver.hpp"

namespace po = boost::program_options;

int main(int argc, char** argv) {
  po::options_description desc("bench-sphere-hopper [options]");
  desc.add_options()("help,h", "show this help")(
      "scene",
      po::value<std::string>()->default_value(std::string(POLYDEM_SOURCE_DIR) + "/hoppers/design1.cfg"),
      "scene file")("threads,t", po::value<int>()->default_value(1), "worker threads")(
      "end-time", po::value<double>()->default_value(2.5), "simulated time, s")(
      "set,s", po::value<std::vector<std::string>>()->composing(), "scene override section.key=value")(
      "initial-csv", po::value<std::string>(),
      "also write the initial bodies as x,y,z,radius (for the peer deck)");
  po::variables_map vm;
  try {
    po::store(po::parse_command_line(argc, argv, desc), vm);
    po::notify(vm);
  } catch (const po::error& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
  if (vm.count("help")) {
    std::cout << desc << "\n";
    return 0;
  }
  std::vector<std::string> overrides;
  if (vm.count("set")) overrides = vm["set"].as<std::vector<std::string>>();
  overrides.push_back("time.end_time=" + std::to_string(vm["end-time"].as<double>()));
  polydem::Scene scene;
  try {
    scene = polydem::load_scene(vm["scene"].as<std::string>(), overrides);
  } catch (const polydem::InputError& e) {
    std::cerr << "bench-sphere-hopper: " << e.what() << "\n";
    return 2;
  }
  if (vm.count("initial-csv")) {
    std::ofstream csv(vm["initial-csv"].as<std::string>());
    csv.precision(17);
    // Orientation as a unit quaternion (body to world) for shapes whose orientation matters.
    csv << "x,y,z,radius,qw,qx,qy,qz\n";
    for (const polydem::BodyInit& b : scene.bodies)
      csv << b.position.x() << "," << b.position.y() << "," << b.position.z() << ","
          << scene.templates[b.template_index].radius << "," << b.orientation.w() << "," << b.orientation.x()
          << "," << b.orientation.y() << "," << b.orientation.z() << "\n";
  }
  const std::size_t initial = scene.bodies.size();
  polydem::Solver solver(std::move(scene), vm["threads"].as<int>());
  const auto steps =
      static_cast<std::int64_t>(std::llround(solver.scene().end_time / solver.scene().time_step));
  double body_steps = 0.0, pair_evaluations = 0.0, sub_contacts = 0.0;
  const auto start = std::chrono::steady_clock::now();
  for (std::int64_t k = 0; k < steps; ++k) {
    body_steps += static_cast<double>(solver.world().body_count());
    solver.step();
    const polydem::World& w = solver.world();
    pair_evaluations += static_cast<double>(w.contacts.sphere_sphere.size());
    for (const polydem::PointSprings& s : w.contacts.cluster.history)
      sub_contacts += static_cast<double>(s.size());
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const polydem::StageProfile& p = solver.profile();
  std::printf(
      "polydem threads=%d steps=%lld particles_initial=%zu loop_seconds=%.3f particle_steps_per_s=%.4g "
      "peak_rss_mb=%.1f particles_final=%zu pairs_per_body_step=%.2f ns_per_pair=%.2f "
      "sub_contacts_per_body_step=%.2f "
      "ns_per_sub_contact=%.2f asleep_fraction=%.4f discharged_kg=%.4f hash=%016llx\n",
      solver.threads(), static_cast<long long>(steps), initial, seconds, body_steps / seconds,
      usage.ru_maxrss / 1024.0, solver.world().body_count(), pair_evaluations / body_steps,
      pair_evaluations > 0 ? 1e9 * p.sphere_sphere / pair_evaluations : 0.0, sub_contacts / body_steps,
      sub_contacts > 0 ? 1e9 * p.multi_sphere / sub_contacts : 0.0,
      p.body_steps > 0 ? static_cast<double>(p.asleep_body_steps) / p.body_steps : 0.0,
      polydem::ng_to_kg(solver.hopper_mass().discharged_ng),
      static_cast<unsigned long long>(solver.state_hash()));
  const polydem::ContactWork& cw = solver.work(polydem::PairKind::kCluster);
  if (cw.candidates > 0)
    std::printf(
        "clusters pairs_past_bounding_per_body_step=%.3f sub_pair_tests_per_body_step=%.3f "
        "touching_pairs_per_body_step=%.3f points_per_touching_pair=%.2f ns_per_sub_pair_test=%.1f\n",
        cw.candidates / body_steps, cw.plane_queries / body_steps, cw.touching / body_steps,
        cw.touching > 0 ? static_cast<double>(cw.contact_points) / cw.touching : 0.0,
        cw.plane_queries > 0 ? 1e9 * p.multi_sphere / cw.plane_queries : 0.0);
  const polydem::PolyhedronWork& pw = solver.polyhedron_pair_work();
  const polydem::PolyhedronWork& ww = solver.polyhedron_wall_work();
  if (pw.plane_queries + ww.plane_queries > 0) {
    // Per touching contact per step: the stage time over the contacts that had an overlap.
    std::printf(
        "polyhedra pair_queries_per_body_step=%.3f pair_contacts_per_body_step=%.3f points_per_contact=%.2f "
        "ns_per_pair_query=%.1f ns_per_pair_contact=%.1f wall_queries_per_body_step=%.3f "
        "wall_contacts_per_body_step=%.3f ns_per_wall_contact=%.1f\n",
        pw.plane_queries / body_steps, pw.touching / body_steps,
        pw.touching > 0 ? static_cast<double>(pw.contact_points) / pw.touching : 0.0,
        pw.plane_queries > 0 ? 1e9 * p.polyhedron / pw.plane_queries : 0.0,
        pw.touching > 0 ? 1e9 * p.polyhedron / pw.touching : 0.0, ww.plane_queries / body_steps,
        ww.touching / body_steps, ww.touching > 0 ? 1e9 * p.polyhedron_wall / ww.touching : 0.0);
  }
  std::printf("stage profile (%lld neighbour rebuilds):\n%s", p.neighbour_rebuilds, p.table().c_str());
  return 0;
}
