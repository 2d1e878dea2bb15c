#include "polydem/pair_kernel.hpp"

#include "polydem/multi_sphere.hpp"
#include "polydem/polyhedron_pair.hpp"
#include "polydem/polyhedron_wall.hpp"
#include "polydem/sphere_polyhedron.hpp"
#include "polydem/sphere_sphere.hpp"
#include "polydem/sphere_wall.hpp"

namespace polydem {

const std::array<PairKindInfo, kPairKindCount>& pair_kinds() {
  static const std::array<PairKindInfo, kPairKindCount> kinds = {{
      {PairKind::kSphereSphere, &StageProfile::sphere_sphere, "another sphere", sphere_sphere_kernels()},
      {PairKind::kCluster, &StageProfile::multi_sphere, "another body", cluster_pair_kernels()},
      {PairKind::kPolyhedronPair, &StageProfile::polyhedron, "another polyhedron", polyhedron_pair_kernels()},
      {PairKind::kSpherePolyhedron, &StageProfile::sphere_polyhedron, "another body",
       sphere_polyhedron_kernels()},
      {PairKind::kSphereWall, &StageProfile::sphere_wall, "a wall", sphere_wall_kernels()},
      {PairKind::kPolyhedronWall, &StageProfile::polyhedron_wall, "a wall", polyhedron_wall_kernels()},
  }};
  return kinds;
}

}  // namespace polydem
