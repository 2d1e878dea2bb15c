// Clusters through the whole pipeline: scene loading, the hopper fill, determinism across thread
// counts, and frames that draw each cluster as its sub-spheres.
#include <gtest/gtest.h>

#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "polydem/error.hpp"
#include "polydem/frame_writer.hpp"
#include "polydem/output_contract.hpp"
#include "test_scenes.hpp"

namespace polydem {
namespace {

namespace fs = std::filesystem;

// A three-sphere cluster, written where the scene can find it.
std::string tri_cluster_file() {
  const fs::path p = fs::temp_directory_path() / ("polydem_tri_" + std::to_string(::getpid()) + ".clu");
  std::ofstream(p) << "# three spheres in a triangle\nbounding_radius 0.0125\n"
                      "0.005 0 0 0.0075\n-0.0025 0.0043 0 0.0075\n-0.0025 -0.0043 0 0.0075\n";
  return p.string();
}

std::vector<std::string> cluster_hopper(double end_time) {
  std::vector<std::string> o = test::small_hopper_overrides(end_time);
  o.push_back("particles.shape=cluster");
  o.push_back("particles.shape_file=" + tri_cluster_file());
  return o;
}

TEST(ClusterHopper, LoadsTemplateWithUnionMassProperties) {
  const Scene s = test::design1(cluster_hopper(0.1));
  ASSERT_EQ(s.templates.size(), 1u);
  const ShapeTemplate& t = s.templates[0];
  EXPECT_EQ(t.kind, ShapeKind::kCluster);
  EXPECT_EQ(t.sphere_radii.size(), 3u);
  EXPECT_FALSE(t.rotation_free);
  // The union is smaller than the sum of the three overlapping spheres.
  const double sum = 3.0 * 950.0 * 4.0 / 3.0 * kPi * std::pow(0.0075, 3);
  EXPECT_LT(t.mass, 0.9 * sum);
  EXPECT_EQ(s.bodies.size(), static_cast<std::size_t>(std::llround(1.5 / t.mass)));
  ASSERT_FALSE(s.notes.empty());
  // The body frame is the principal frame: the sub-sphere centroid sits at the origin for this
  // symmetric cluster.
  Vec3 c = Vec3::Zero();
  for (const Vec3& x : t.sphere_centers) c += x;
  EXPECT_LT(c.norm() / 3.0, 1e-5);
}

TEST(ClusterHopper, BadTemplateIsNamed) {
  const fs::path p = fs::temp_directory_path() / ("polydem_bad_" + std::to_string(::getpid()) + ".clu");
  std::ofstream(p) << "0 0 0 -0.01\n";
  try {
    test::design1({"particles.shape=cluster", "particles.shape_file=" + p.string()});
    FAIL();
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("--set particles.shape_file"), std::string::npos) << what;
    EXPECT_NE(what.find(p.string() + ":1"), std::string::npos) << what;
  }
}

TEST(ClusterHopper, DeterministicForOneAndTwoThreads) {
  const Scene scene = test::design1(cluster_hopper(0.45));
  auto run = [&](int threads) {
    Solver solver(scene, threads);
    const long long steps = std::llround(0.45 / scene.time_step);  // fill, gate at 0.25-0.35 s, discharge
    for (long long k = 0; k < steps; ++k) solver.step();
    EXPECT_GT(solver.world().discharged_count, 0);
    return solver.state_hash();
  };
  EXPECT_EQ(run(1), run(2));
}

TEST(ClusterHopper, FrameDrawsSubSpheres) {
  Solver solver(test::design1(cluster_hopper(0.1)), 1);
  for (int k = 0; k < 500; ++k) solver.step();
  const fs::path p =
      fs::temp_directory_path() / ("polydem_cluster_frame_" + std::to_string(::getpid()) + ".vtu");
  write_particles_vtu(p, solver);
  vtkNew<vtkXMLUnstructuredGridReader> reader;
  reader->SetFileName(p.string().c_str());
  reader->Update();
  vtkUnstructuredGrid* grid = reader->GetOutput();
  const World& w = solver.world();
  ASSERT_EQ(grid->GetNumberOfPoints(), static_cast<vtkIdType>(3 * w.body_count()));
  vtkDataArray* id = grid->GetPointData()->GetArray(std::string(contract::kId).c_str());
  vtkDataArray* radius = grid->GetPointData()->GetArray(std::string(contract::kRadius).c_str());
  vtkDataArray* center = grid->GetPointData()->GetArray(std::string(contract::kCenter).c_str());
  ASSERT_TRUE(id && radius && center);
  std::set<long long> ids;
  for (vtkIdType k = 0; k < grid->GetNumberOfPoints(); ++k) {
    ids.insert(static_cast<long long>(id->GetTuple1(k)));
    EXPECT_DOUBLE_EQ(radius->GetTuple1(k), 0.0075);
    // Each point is a sub-sphere centre within the body's bounding radius of its centre of mass.
    double x[3], c[3];
    grid->GetPoint(k, x);
    center->GetTuple(k, c);
    EXPECT_LT((Vec3(x[0], x[1], x[2]) - Vec3(c[0], c[1], c[2])).norm(), 0.0125);
  }
  EXPECT_EQ(ids.size(), w.body_count());
  fs::remove(p);
}

}  // namespace
}  // namespace polydem
