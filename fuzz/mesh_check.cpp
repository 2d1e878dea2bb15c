#include "mesh_check.hpp"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "fuzz_input.hpp"
#include "polydem/error.hpp"
#include "polydem/polyhedron_shape.hpp"
#include "vtk_quiet.hpp"

namespace polydem::fuzz {

void read_polyhedron(const std::filesystem::path& file) {
  silence_vtk();
  try {
    const PolyhedronShape shape = PolyhedronShape::read(file.string());
    fuzz_check(std::isfinite(shape.volume()) && shape.volume() > 0.0, "volume not positive");
    fuzz_check(std::isfinite(shape.bounding_radius()) && shape.bounding_radius() > 0.0,
               "bounding radius not positive");
    fuzz_check(shape.unit_principal_inertia().allFinite() && shape.unit_principal_inertia().minCoeff() > 0.0,
               "inertia not positive");
    fuzz_check(shape.face_count() >= 4, "fewer than four faces");
    // Euler's formula for a sphere-like convex solid, on the merged polygon faces.
    fuzz_check(shape.vertex_count() - shape.edge_count() + shape.face_count() == 2, "V - E + F != 2");
    const double slack = 1e-6 * shape.bounding_radius();
    for (int f = 0; f < shape.face_count(); ++f) {
      const PolyhedronFace& face = shape.faces()[f];
      fuzz_check(std::abs(face.normal.norm() - 1.0) < 1e-9, "face normal not unit");
      for (const int v : shape.face_loop(f))
        fuzz_check(v >= 0 && v < shape.vertex_count(), "face loop names no vertex");
      // Convexity: every vertex lies behind every face plane.
      for (const Vec3& x : shape.vertices())
        fuzz_check(face.normal.dot(x) <= face.offset + slack,
                   "vertex outside face plane " + std::to_string(f));
    }
  } catch (const InputError&) {
  }
}

bool obj_hits_known_vtk_defect(std::string_view text) {
  // Counts of "vt" and "vn" statements, then every face corner "v/t/n" against them. A corner index that
  // is not a plain positive number counts as out of range: the filter only needs to be conservative.
  long counts[3] = {0, 0, 0};  // unused, texture coordinates, normals
  std::vector<std::string_view> faces;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = std::min(text.find_first_of("\n\r", start), text.size());
    std::string_view line = text.substr(start, end - start);
    while (!line.empty() && (line.front() == ' ' || line.front() == '\t')) line.remove_prefix(1);
    // A statement is its first word: "vtl" is not "vt".
    const std::string_view keyword = line.substr(0, line.find_first_of(" \t"));
    if (keyword == "vt") ++counts[1];
    if (keyword == "vn") ++counts[2];
    if (!line.empty() && line.front() == 'f') faces.push_back(line);
    start = end + 1;
  }
  for (std::string_view face : faces) {
    face.remove_prefix(1);
    while (!face.empty()) {
      const std::size_t gap = face.find_first_not_of(" \t");
      if (gap == std::string_view::npos) break;
      face.remove_prefix(gap);
      const std::string_view corner = face.substr(0, face.find_first_of(" \t"));
      face.remove_prefix(corner.size());
      std::size_t from = corner.find('/');
      for (int part = 1; part <= 2 && from != std::string_view::npos; ++part) {
        const std::size_t to = corner.find('/', from + 1);
        const std::string index(corner.substr(from + 1, to == std::string_view::npos ? to : to - from - 1));
        if (!index.empty()) {
          char* end = nullptr;
          const long value = std::strtol(index.c_str(), &end, 10);
          if (*end != '\0' || value < 1 || value > counts[part]) return true;
        }
        from = to;
      }
    }
  }
  return false;
}

bool stl_hits_known_vtk_defect(std::string_view bytes) {
  if (bytes.size() < 84) return false;
  std::uint32_t triangles = 0;
  for (int i = 3; i >= 0; --i) triangles = (triangles << 8) | static_cast<unsigned char>(bytes[80 + i]);
  return 50.0 * triangles > 16.0 * static_cast<double>(bytes.size());
}

}  // namespace polydem::fuzz
