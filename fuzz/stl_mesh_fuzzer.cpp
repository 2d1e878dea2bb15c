// Fuzz target: an STL polyhedron template (ASCII or binary; VTK's reader tells them apart) through
// PolyhedronShape::read, as obj_mesh_fuzzer does for OBJ.
#include <cstddef>
#include <cstdint>

#include "fuzz_input.hpp"
#include "mesh_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  polydem::fuzz::read_polyhedron(polydem::fuzz::write_input("shape.stl", data, size));
  return 0;
}
