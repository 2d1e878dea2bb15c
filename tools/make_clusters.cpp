// polydem-make-clusters: writes a multi-sphere template (.clu) that approximates a closed convex mesh with
// N inscribed sub-spheres (paper section 2.2; CLS1/2/3 = 30/20/10 sub-spheres approximating PS1, PS2 and
// the cube, section 4). The fit is fit_spheres_in_convex_mesh in tools/sphere_fit.cpp: greedy maximum
// coverage of the mesh volume by inscribed spheres, deterministic for given options.
//
// The file is written in the mesh frame with bounding_radius = the largest vertex distance from the mesh
// origin, so the reader checks that every sub-sphere stays inside the characteristic sphere.
#include <boost/program_options.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "polydem/atomic_file.hpp"
#include "polydem/cluster_shape.hpp"
#include "polydem/error.hpp"
#include "polydem/wall_mesh.hpp"
#include "sphere_fit.hpp"

namespace po = boost::program_options;

namespace polydem {
namespace {

std::string fmt(const char* format, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, value);
  return buffer;
}

int run(const std::string& mesh_path, const std::string& output, const SphereFitSettings& settings,
        double tolerance, const std::string& command_line) {
  const auto start = std::chrono::steady_clock::now();
  const Wall mesh = read_wall_mesh(mesh_path, mesh_path);
  const SphereFit fit = fit_spheres_in_convex_mesh(mesh.vertices, mesh.triangles, settings, mesh_path);

  double bounding = 0.0;
  for (const Vec3& v : mesh.vertices) bounding = std::max(bounding, v.norm());
  ClusterFile file;
  file.spheres = fit.spheres;
  file.bounding_radius = bounding;
  const ClusterShape shape(fit.spheres, output, tolerance);
  const UnionMassProperties& p = shape.union_properties();
  const double sphere_volume = 4.0 / 3.0 * kPi * bounding * bounding * bounding;
  double smallest = fit.spheres[0].radius, largest = fit.spheres[0].radius;
  for (const SubSphere& s : fit.spheres) {
    smallest = std::min(smallest, s.radius);
    largest = std::max(largest, s.radius);
  }

  const std::vector<std::string> comment = {
      "polydem multi-sphere template: " + std::to_string(fit.spheres.size()) + " sub-spheres inscribed in " +
          mesh_path,
      "written by: " + command_line,
      "union volume " + fmt("%.6e", p.volume) + " m^3 (+-" + fmt("%.2g", p.volume_bound) +
          ") = " + fmt("%.4f", p.volume / fit.polyhedron_volume) + " of the mesh volume " +
          fmt("%.6e", fit.polyhedron_volume) + " m^3 and " + fmt("%.4f", p.volume / sphere_volume) +
          " of the sphere of radius bounding_radius",
      "frame: the mesh frame (the loader moves it to the centre of mass and principal axes)"};
  write_text_atomically(output, format_cluster_file(file, comment));

  // Read the file back so what is reported is what was committed.
  const ClusterShape written = ClusterShape::load(output, tolerance);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << written.summary(950.0) << "\n"
            << "  mesh volume " << fmt("%.6e", fit.polyhedron_volume) << " m^3, union / mesh "
            << fmt("%.4f", written.volume() / fit.polyhedron_volume)
            << ", union / sphere(R = " << fmt("%.4g", 1e3 * bounding) << " mm) "
            << fmt("%.4f", written.volume() / sphere_volume) << ", relative volume bound "
            << fmt("%.2g", written.union_properties().volume_bound / written.volume())
            << "\n  sub-sphere radii " << fmt("%.3f", 1e3 * smallest) << " .. " << fmt("%.3f", 1e3 * largest)
            << " mm, sample spacing " << fmt("%.3f", 1e3 * fit.sample_spacing) << " mm, "
            << fmt("%.1f", seconds) << " s\n";
  return 0;
}

}  // namespace
}  // namespace polydem

int main(int argc, char** argv) {
  using namespace polydem;
  po::options_description options(
      "Usage: polydem-make-clusters --mesh MESH --spheres N --output FILE [options]\n\n"
      "Inscribes N sub-spheres into a closed convex OBJ/STL mesh (metres) by greedy maximum volume\n"
      "coverage and writes a .clu multi-sphere template. Deterministic: the same options give the same "
      "file.\n\n"
      "Example:\n  polydem-make-clusters --mesh meshes/ps1.obj --spheres 30 --output "
      "meshes/cls1.clu\n\nOptions");
  SphereFitSettings settings;
  options.add_options()("help,h", "show this help")("mesh,m", po::value<std::string>(),
                                                    "closed convex triangle mesh (.obj or .stl), metres")(
      "spheres,n", po::value<int>(&settings.sphere_count), "number of sub-spheres")(
      "output,o", po::value<std::string>(), "the .clu file to write")(
      "grid", po::value<int>(&settings.grid_cells)->default_value(settings.grid_cells),
      "sample cells along the longest side of the mesh bounding box")(
      "stride", po::value<int>(&settings.candidate_stride)->default_value(settings.candidate_stride),
      "candidate centres on every stride-th sample per axis")(
      "min-radius", po::value<double>(&settings.min_radius)->default_value(settings.min_radius),
      "smallest sub-sphere radius allowed, m")(
      "tolerance", po::value<double>()->default_value(kDefaultUnionVolumeTolerance),
      "relative volume error bound for the reported union properties");
  po::variables_map vm;
  try {
    po::store(po::parse_command_line(argc, argv, options), vm);
    po::notify(vm);
  } catch (const std::exception& e) {
    std::cerr << "polydem-make-clusters: " << e.what() << "\n";
    return 2;
  }
  if (vm.count("help")) {
    std::cout << options << "\n";
    return 0;
  }
  if (!vm.count("mesh") || !vm.count("spheres") || !vm.count("output")) {
    std::cerr << "polydem-make-clusters: --mesh, --spheres and --output are required (see --help)\n";
    return 2;
  }
  std::string command_line = "polydem-make-clusters";
  for (int i = 1; i < argc; ++i) command_line += std::string(" ") + argv[i];
  try {
    return run(vm["mesh"].as<std::string>(), vm["output"].as<std::string>(), settings,
               vm["tolerance"].as<double>(), command_line);
  } catch (const InputError& e) {
    std::cerr << "polydem-make-clusters: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "polydem-make-clusters: " << e.what() << "\n";
    return 1;
  }
}
