// polydem-make-polyhedra: writes the paper's three polyhedral shapes (Höhner et al. 2012, §4 and Fig. 6:
// PS1/PS2/PS3 with 112/24/12 triangles) as OBJ meshes in metres, centred on the origin.
//
// The figure is lost, so the constructions are guesses with the right counts (docs/hoehner2012.md,
// Particles):
//   ps1  UV sphere, 8 longitudes x 8 latitude bands: 58 vertices, 112 triangles, every vertex on the sphere;
//   ps2  cube plus one apex over each face, the apexes pushed out to the sphere: 14 vertices, 24 triangles;
//   cube 8 vertices, 12 triangles.
// Sizing ("same characteristic diameter d", paper §4) has two readings:
//   A (default, --sizing inscribed):     every vertex on the sphere of diameter d (cube edge d/sqrt(3));
//   B (--sizing circumscribed):          the sphere of diameter d inscribed in the polyhedron, i.e. the
//                                        nearest face plane at d/2 from the centre (cube edge = d).
// Triangles are wound counter-clockwise seen from outside (outward right-hand normals).
#include <array>
#include <boost/program_options.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include "polydem/types.hpp"

namespace po = boost::program_options;
namespace fs = std::filesystem;

namespace polydem {
namespace {

enum class Sizing { kInscribed, kCircumscribed };

struct TriangleMesh {
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 3>> triangles;
};

// Every shape here is convex and star-shaped about the origin, so a triangle is outward exactly when its
// right-hand normal points away from the origin; fixing the winding here keeps the constructions simple.
void add_outward(TriangleMesh& mesh, int a, int b, int c) {
  const Vec3& pa = mesh.vertices[a];
  const Vec3 n = (mesh.vertices[b] - pa).cross(mesh.vertices[c] - pa);
  if (n.dot(pa + mesh.vertices[b] + mesh.vertices[c]) < 0.0) std::swap(b, c);
  mesh.triangles.push_back({a, b, c});
}

// Unit-radius UV sphere: poles on the z axis, `bands` latitude bands of equal polar angle, `longitudes`
// meridians. Each band between two rings is a ring of trapezoids (planar, since both rings are circles
// symmetric about each meridian pair), split into two triangles; the polar bands are triangle fans.
TriangleMesh uv_sphere(int longitudes, int bands) {
  TriangleMesh mesh;
  mesh.vertices.emplace_back(0.0, 0.0, 1.0);
  for (int i = 1; i < bands; ++i) {
    const double theta = kPi * i / bands;
    for (int j = 0; j < longitudes; ++j) {
      const double phi = 2.0 * kPi * j / longitudes;
      mesh.vertices.emplace_back(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                                 std::cos(theta));
    }
  }
  mesh.vertices.emplace_back(0.0, 0.0, -1.0);
  const int south = static_cast<int>(mesh.vertices.size()) - 1;
  auto ring = [&](int i, int j) { return 1 + (i - 1) * longitudes + (j % longitudes); };
  for (int j = 0; j < longitudes; ++j) {
    add_outward(mesh, 0, ring(1, j), ring(1, j + 1));
    add_outward(mesh, south, ring(bands - 1, j + 1), ring(bands - 1, j));
    for (int i = 1; i + 1 < bands; ++i) {
      add_outward(mesh, ring(i, j), ring(i + 1, j), ring(i + 1, j + 1));
      add_outward(mesh, ring(i, j), ring(i + 1, j + 1), ring(i, j + 1));
    }
  }
  return mesh;
}

// Cube with corners on the unit sphere; with `apexes`, each face becomes a four-triangle pyramid whose
// apex is the face centre pushed out to the unit sphere (a tetrakis-like hexahedron). The apex at radius
// 1 stays below the neighbouring pyramids' planes because 1 < 2/sqrt(3), so the result is strictly convex.
TriangleMesh cube_on_sphere(bool apexes) {
  TriangleMesh mesh;
  const double a = 1.0 / std::sqrt(3.0);
  for (int k = 0; k < 8; ++k)
    mesh.vertices.emplace_back((k & 1) ? a : -a, (k & 2) ? a : -a, (k & 4) ? a : -a);
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      // The four corners of this face in cyclic order around the face.
      const int bit = 1 << axis, u = 1 << ((axis + 1) % 3), v = 1 << ((axis + 2) % 3);
      const int base = side ? bit : 0;
      const std::array<int, 4> quad = {base, base | u, base | u | v, base | v};
      if (apexes) {
        Vec3 apex = Vec3::Zero();
        apex[axis] = side ? 1.0 : -1.0;
        mesh.vertices.push_back(apex);
        const int c = static_cast<int>(mesh.vertices.size()) - 1;
        for (int k = 0; k < 4; ++k) add_outward(mesh, c, quad[k], quad[(k + 1) % 4]);
      } else {
        add_outward(mesh, quad[0], quad[1], quad[2]);
        add_outward(mesh, quad[0], quad[2], quad[3]);
      }
    }
  }
  return mesh;
}

// Distance from the origin to the nearest triangle plane (the inscribed-sphere radius of a convex mesh
// around the origin).
double inradius(const TriangleMesh& mesh) {
  double r = std::numeric_limits<double>::infinity();
  for (const auto& t : mesh.triangles) {
    const Vec3& p = mesh.vertices[t[0]];
    const Vec3 n = (mesh.vertices[t[1]] - p).cross(mesh.vertices[t[2]] - p).normalized();
    r = std::min(r, n.dot(p));
  }
  return r;
}

void write_obj(const TriangleMesh& unit, double diameter, Sizing sizing, const std::string& name,
               const fs::path& path) {
  // Unit meshes have their vertices on the unit sphere.
  const double scale = sizing == Sizing::kInscribed ? 0.5 * diameter : 0.5 * diameter / inradius(unit);
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path.string() + ": cannot write");
  char line[160];
  out << "# " << name << ": " << unit.vertices.size() << " vertices, " << unit.triangles.size()
      << " triangles, coordinates in metres, centred on the origin\n";
  std::snprintf(line, sizeof line, "# written by polydem-make-polyhedra --diameter %.10g --sizing %s\n",
                diameter, sizing == Sizing::kInscribed ? "inscribed" : "circumscribed");
  out << line;
  out << "# triangles wound counter-clockwise seen from outside\n";
  for (const Vec3& v : unit.vertices) {
    std::snprintf(line, sizeof line, "v %.17g %.17g %.17g\n", scale * v.x(), scale * v.y(), scale * v.z());
    out << line;
  }
  for (const auto& t : unit.triangles) out << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
  if (!out) throw std::runtime_error(path.string() + ": write failed");
}

}  // namespace
}  // namespace polydem

int main(int argc, char** argv) {
  using namespace polydem;
  po::options_description options(
      "Usage: polydem-make-polyhedra [options]\n\n"
      "Writes ps1.obj (UV sphere 8x8, 112 triangles), ps2.obj (cube + 6 apexes, 24 triangles) and cube.obj\n"
      "(12 triangles), in metres, centred on the origin.\n\n"
      "Example:\n  polydem-make-polyhedra --out-dir meshes\n"
      "  polydem-make-polyhedra --sizing circumscribed --out-dir /tmp/reading-b\n\nOptions");
  options.add_options()("help,h", "show this help")("out-dir,o", po::value<std::string>()->default_value("."),
                                                    "directory for the .obj files")(
      "diameter,d", po::value<double>()->default_value(0.025), "characteristic diameter d, m (paper §4)")(
      "sizing", po::value<std::string>()->default_value("inscribed"),
      "inscribed: vertices on the d sphere (reading A); circumscribed: d sphere inside, cube edge = d "
      "(reading B)");
  po::variables_map vm;
  try {
    po::store(po::parse_command_line(argc, argv, options), vm);
    po::notify(vm);
  } catch (const std::exception& e) {
    std::cerr << "polydem-make-polyhedra: " << e.what() << "\n";
    return 2;
  }
  if (vm.count("help")) {
    std::cout << options << "\n";
    return 0;
  }
  const std::string sizing_name = vm["sizing"].as<std::string>();
  if (sizing_name != "inscribed" && sizing_name != "circumscribed") {
    std::cerr << "polydem-make-polyhedra: --sizing must be 'inscribed' or 'circumscribed', not '"
              << sizing_name << "'\n";
    return 2;
  }
  const double diameter = vm["diameter"].as<double>();
  if (!(diameter > 0.0) || !std::isfinite(diameter)) {
    std::cerr << "polydem-make-polyhedra: --diameter must be a positive number of metres\n";
    return 2;
  }
  const Sizing sizing = sizing_name == "inscribed" ? Sizing::kInscribed : Sizing::kCircumscribed;
  const fs::path dir = vm["out-dir"].as<std::string>();
  try {
    fs::create_directories(dir);
    write_obj(uv_sphere(8, 8), diameter, sizing, "ps1", dir / "ps1.obj");
    write_obj(cube_on_sphere(true), diameter, sizing, "ps2", dir / "ps2.obj");
    write_obj(cube_on_sphere(false), diameter, sizing, "cube", dir / "cube.obj");
  } catch (const std::exception& e) {
    std::cerr << "polydem-make-polyhedra: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
