// Fuzz target: a .clu multi-sphere template through ClusterShape::load (the .clu parser, then the union's
// mass properties on the octree and the principal frame). The octree is refined to a 5 % volume bound
// rather than the loader's 0.1 %: the same code runs, a few levels shallower, so that an input takes
// milliseconds instead of the seconds (under ASan) that the full depth costs; the depth itself is
// tested against exact volumes in tests/solver/cluster_shape_test.cpp.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "fuzz_input.hpp"
#include "polydem/cluster_shape.hpp"
#include "polydem/error.hpp"

namespace {

constexpr double kVolumeTolerance = 0.05;

// A recorded finding in cluster_shape.cpp, not fixed there yet (fuzz/README.md, fuzz/crashes/cluster_file/):
// the loader takes any finite radius and centre, but the union's inertia grows as r^5 and its volume as
// r^3, so beyond about 1e61 m the inertia overflows to inf (the volume beyond 1e102 m) and below about
// 1e-62 m it underflows (the volume to 0 below 1e-108 m); the shape is accepted with an infinite or zero
// volume or inertia, and two tiny spheres take minutes in the octree before it gives up. Inputs with a
// finite non-zero number beyond 1e50 or below 1e-50 in magnitude (a margin for the octree's smaller
// boxes) are skipped until check_spheres refuses them; no DEM template comes near either bound.
bool clu_hits_known_size_defect(std::string_view text) {
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t begin = text.find_first_not_of(" \t\r\n\v\f", start);
    if (begin == std::string_view::npos) break;
    const std::size_t end = std::min(text.find_first_of(" \t\r\n\v\f", begin), text.size());
    const std::string token(text.substr(begin, end - begin));
    char* stop = nullptr;
    const double value = std::strtod(token.c_str(), &stop);
    if (stop != token.c_str() && std::isfinite(value) && value != 0.0 &&
        !(std::abs(value) >= 1e-50 && std::abs(value) <= 1e50))
      return true;
    start = end;
  }
  return false;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (clu_hits_known_size_defect(polydem::fuzz::as_text(data, size))) return 0;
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
