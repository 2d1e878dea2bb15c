// Fuzz target: a .clu multi-sphere template through ClusterShape::load (the .clu parser, then the union's
// mass properties on the octree and the principal frame). The octree is refined to a 5 % volume bound
// rather than the loader's 0.1 %: the same code runs, a few levels shallower, so that an input takes
// milliseconds instead of the seconds (under ASan) that the full depth costs; the depth itself is
// tested against exact volumes in tests/solver/cluster_shape_test.cpp.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "fuzz_input.hpp"
#include "polydem/cluster_shape.hpp"
#include "polydem/error.hpp"

namespace {

constexpr double kVolumeTolerance = 0.05;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path file = polydem::fuzz::write_input("shape.clu", data, size);
  try {
    const polydem::ClusterShape shape = polydem::ClusterShape::load(file.string(), kVolumeTolerance);
    using polydem::fuzz::fuzz_check;
    fuzz_check(std::isfinite(shape.volume()) && shape.volume() > 0.0, "cluster volume not positive");
    fuzz_check(std::isfinite(shape.bounding_radius()) && shape.bounding_radius() > 0.0,
               "cluster bounding radius not positive");
    const polydem::Vec3 inertia = shape.principal_inertia(1.0);
    fuzz_check(inertia.allFinite() && inertia.minCoeff() > 0.0, "cluster inertia not positive");
    for (const polydem::SubSphere& s : shape.spheres())
      fuzz_check(s.centre.norm() + s.radius <= shape.bounding_radius() * (1.0 + 1e-12),
                 "sub-sphere beyond the bounding radius");
  } catch (const polydem::InputError&) {
  }
  return 0;
}
