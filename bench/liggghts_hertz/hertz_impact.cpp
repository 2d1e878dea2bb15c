// bench-hertz-impact: one normal impact under the Hertz-Mindlin law in polydem, a sphere pair head-on or
// a sphere on a flat wall, in a scene built in code (no scene keys needed). Prints the restitution (rebound
// over impact speed) and the contact duration (between the interpolated zero crossings of the gap), so
// compare.py can put them beside LIGGGHTS' `model hertz` for the same spheres, material and time step.
#include <boost/program_options.hpp>
#include <cstdio>
#include <iostream>
#include <string>

#include "polydem/error.hpp"
#include "polydem/scene.hpp"
#include "polydem/solver.hpp"
#include "polydem/wall_mesh.hpp"

namespace po = boost::program_options;
using namespace polydem;

namespace {

void add_sphere(Scene& s, const Vec3& position, const Vec3& velocity) {
  BodyInit b;
  b.position = position;
  b.velocity = velocity;
  s.bodies.push_back(b);
}

}  // namespace

int main(int argc, char** argv) {
  std::string kind;
  double diameter, density, youngs, poisson, restitution, speed, dt;
  po::options_description opts("bench-hertz-impact options");
  opts.add_options()("help", "this text")("kind", po::value(&kind)->default_value("wall"), "pair | wall")(
      "diameter", po::value(&diameter)->default_value(0.025), "m")(
      "density", po::value(&density)->default_value(950.0), "kg/m^3")(
      "youngs", po::value(&youngs)->default_value(1e7), "Pa")("poisson",
                                                              po::value(&poisson)->default_value(0.3), "-")(
      "restitution", po::value(&restitution)->default_value(0.7), "e")(
      "speed", po::value(&speed)->default_value(1.0), "m/s, relative impact speed")(
      "dt", po::value(&dt)->default_value(1e-5), "s");
  po::variables_map vm;
  try {
    po::store(po::parse_command_line(argc, argv, opts), vm);
    po::notify(vm);
  } catch (const std::exception& e) {
    std::cerr << "bench-hertz-impact: " << e.what() << "\n";
    return 2;
  }
  if (vm.count("help")) {
    std::cout << opts;
    return 0;
  }
  if (kind != "pair" && kind != "wall") {
    std::cerr << "bench-hertz-impact: --kind " << kind << ": expected pair or wall\n";
    return 2;
  }
  Scene s;
  s.source = "bench-hertz-impact";
  const double r = diameter / 2.0;
  s.templates.push_back(make_sphere_template("sphere", r, density));
  ContactModel m;
  m.law = ContactLaw::kHertzMindlin;
  m.youngs_modulus = youngs;
  m.poisson_ratio = poisson;
  m.restitution = restitution;
  m.friction = 0.0;
  s.particle_particle = m;
  s.particle_wall = m;
  s.gravity = Vec3::Zero();
  s.time_step = dt;
  s.probe.floor_z = -1e9;
  s.probe.sink_z = -2e9;
  const double gap0 = 1e-5;  // m, the bodies start this far apart
  if (kind == "pair") {
    add_sphere(s, Vec3(-r - gap0 / 2.0, 0, 0), Vec3(speed / 2.0, 0, 0));
    add_sphere(s, Vec3(r + gap0 / 2.0, 0, 0), Vec3(-speed / 2.0, 0, 0));
  } else {
    const double h = 0.1;
    s.walls.push_back(build_wall("floor", {Vec3(-h, -h, 0), Vec3(h, -h, 0), Vec3(h, h, 0), Vec3(-h, h, 0)},
                                 {{0, 1, 2}, {0, 2, 3}}, "bench floor"));
    add_sphere(s, Vec3(0.03, -0.01, r + gap0), Vec3(0, 0, -speed));
  }
  try {
    Solver solver(s, 1);
    const World& w = solver.world();
    auto gap = [&] {
      return kind == "pair" ? (w.position[1] - w.position[0]).norm() - 2.0 * r : w.position[0].z() - r;
    };
    auto approach = [&] {
      return kind == "pair" ? w.velocity[0].x() - w.velocity[1].x() : -w.velocity[0].z();
    };
    double previous = gap(), t_start = -1.0, t_end = -1.0;
    for (int k = 0; k < 10000000 && t_end < 0.0; ++k) {
      solver.step();
      const double g = gap(), t = w.time;
      if (previous > 0.0 && g <= 0.0) t_start = t - dt * g / (g - previous);
      if (previous <= 0.0 && g > 0.0 && t_start >= 0.0) t_end = t - dt * g / (g - previous);
      previous = g;
    }
    if (t_end < 0.0) {
      std::cerr << "bench-hertz-impact: the bodies did not separate\n";
      return 3;
    }
    std::printf("restitution %.9g duration %.9g\n", -approach() / speed, t_end - t_start);
  } catch (const InputError& e) {
    std::cerr << "bench-hertz-impact: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
