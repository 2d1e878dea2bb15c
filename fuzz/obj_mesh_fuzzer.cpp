// Fuzz target: an OBJ polyhedron template through PolyhedronShape::read (VTK's OBJ reader, then
// read_triangle_mesh's fan triangulation, then welding and every validity check of the shape).
#include <cstddef>
#include <cstdint>

#include "fuzz_input.hpp"
#include "mesh_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  polydem::fuzz::read_polyhedron(polydem::fuzz::write_input("shape.obj", data, size));
  return 0;
}
