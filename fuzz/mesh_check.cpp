#include "mesh_check.hpp"

#include <cmath>
#include <string>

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

}  // namespace polydem::fuzz
