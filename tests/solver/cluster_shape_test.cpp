// Cluster templates: the union integration is checked against closed forms (one ball exactly, two
// overlapping balls by the lens formula and a solid-of-revolution quadrature, disjoint balls by the
// parallel-axis theorem) within the error bounds it states; the body frame is checked by integrating again
// in it; every reader error must name file, line and reason; the generator must refuse impossible counts.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "polydem/cluster_shape.hpp"
#include "polydem/error.hpp"
#include "sphere_fit.hpp"

namespace polydem {
namespace {

double ball_volume(double r) {
  return 4.0 / 3.0 * kPi * r * r * r;
}

// Second-moment tensor of the union of two equal balls (radius r, centres a and a + d e_x, d < 2r) about
// its centroid, by slicing along x: each slice is a disc of radius^2 rho2(x), and on each of the two
// pieces rho2 is a quadratic, so 5-point Gauss-Legendre integrates the degree <= 6 integrands exactly.
struct Revolution {
  double volume = 0.0;
  double centroid_x = 0.0;  // relative to the first centre
  Mat3 second = Mat3::Zero();
};

Revolution two_ball_union(double r, double d) {
  const double nodes[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831,
                           0.9061798459386640};
  const double weights[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889, 0.4786286704993665,
                             0.2369268850561891};
  // Integrals of rho2, x rho2, x^2 rho2 and rho2^2 over the union's length.
  double m[4] = {0, 0, 0, 0};
  const auto piece = [&](double x0, double x1, double centre) {
    for (int k = 0; k < 5; ++k) {
      const double x = 0.5 * (x0 + x1) + 0.5 * (x1 - x0) * nodes[k];
      const double w = 0.5 * (x1 - x0) * weights[k];
      const double rho2 = r * r - (x - centre) * (x - centre);
      m[0] += w * rho2;
      m[1] += w * x * rho2;
      m[2] += w * x * x * rho2;
      m[3] += w * rho2 * rho2;
    }
  };
  piece(-r, 0.5 * d, 0.0);
  piece(0.5 * d, d + r, d);
  Revolution out;
  out.volume = kPi * m[0];
  out.centroid_x = m[1] / m[0];
  // Disc of radius^2 q: integral of y^2 over it is pi q^2 / 4, of y^2 + z^2 is pi q^2 / 2.
  const double xx = kPi * (m[2] - 2.0 * out.centroid_x * m[1] + out.centroid_x * out.centroid_x * m[0]);
  out.second(0, 0) = kPi * m[3] / 2.0;
  out.second(1, 1) = out.second(2, 2) = xx + kPi * m[3] / 4.0;
  return out;
}

TEST(UnionMass, TwoOverlappingBallsMatchTheLensFormula) {
  const double r = 5e-3, d = 6e-3;  // m; the balls overlap by 4 mm
  const Vec3 a(1.3e-3, -0.7e-3, 2.1e-3);
  const std::vector<SubSphere> spheres = {{a, r}, {a + Vec3(d, 0, 0), r}};
  const UnionMassProperties p = union_mass_properties(spheres, 1e-3, "lens");

  const double h = r - 0.5 * d;  // height of each cap of the lens
  const double lens = 2.0 * kPi * h * h * (3.0 * r - h) / 3.0;
  const double exact = 2.0 * ball_volume(r) - lens;
  ASSERT_GT(lens, 0.1 * exact);  // the overlap matters: the sum of the balls would be far off
  EXPECT_LE(p.volume_bound, 1e-3 * exact);
  EXPECT_LE(std::abs(p.volume - exact), p.volume_bound);

  const Revolution rev = two_ball_union(r, d);
  EXPECT_NEAR(rev.volume, exact, 1e-12 * exact);  // the quadrature reproduces the lens formula
  EXPECT_NEAR(rev.centroid_x, 0.5 * d, 1e-12 * d);
  EXPECT_LE((p.centroid - (a + Vec3(0.5 * d, 0, 0))).norm(), p.centroid_bound);
  EXPECT_LE((p.second_moment - rev.second).norm(), std::sqrt(3.0) * p.second_moment_bound);
  // The spectral norm bounds every eigenvalue shift; the Frobenius check above allows for rank 3.
  const Eigen::SelfAdjointEigenSolver<Mat3> error(p.second_moment - rev.second);
  EXPECT_LE(error.eigenvalues().cwiseAbs().maxCoeff(), p.second_moment_bound);
  // The tensor bound weighs the boundary leaves by |x - g|^2, up to (d/2 + r)^2 = 64 mm^2, against
  // J_yy / V of about 19 mm^2 here, so at a 1e-3 volume bound it stays below 5e-3 of the moment.
  EXPECT_LT(p.second_moment_bound, 5e-3 * rev.second(1, 1));
}

TEST(UnionMass, TighterToleranceTightensTheBound) {
  const std::vector<SubSphere> spheres = {{Vec3(0, 0, 0), 1.0}, {Vec3(1.2, 0.3, 0), 0.8}};
  const UnionMassProperties coarse = union_mass_properties(spheres, 1e-2, "pair");
  const UnionMassProperties fine = union_mass_properties(spheres, 1e-4, "pair");
  EXPECT_LE(coarse.volume_bound, 1e-2 * coarse.volume);
  EXPECT_LE(fine.volume_bound, 1e-4 * fine.volume);
  EXPECT_GT(fine.octree_depth, coarse.octree_depth);
  // Both bracket the same true volume.
  EXPECT_LE(std::abs(fine.volume - coarse.volume), fine.volume_bound + coarse.volume_bound);
}

TEST(ClusterShape, SingleSphereIsExact) {
  const double r = 3e-3, rho = 950.0;
  const Vec3 c(1e-3, -2e-3, 4e-3);
  const ClusterShape shape({{c, r}}, "one");
  const double m = rho * 4.0 / 3.0 * kPi * r * r * r;
  EXPECT_DOUBLE_EQ(shape.volume(), 4.0 / 3.0 * kPi * r * r * r);
  EXPECT_DOUBLE_EQ(shape.mass(rho), m);
  for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(shape.principal_inertia(rho)[k], 0.4 * m * r * r);
  EXPECT_EQ(shape.centre_of_mass(), c);
  EXPECT_EQ(shape.union_properties().volume_bound, 0.0);
  EXPECT_EQ(shape.union_properties().second_moment_bound, 0.0);
  EXPECT_EQ(shape.axes(), Mat3::Identity());
  ASSERT_EQ(shape.spheres().size(), 1u);
  EXPECT_EQ(shape.spheres()[0].centre, Vec3::Zero());
  EXPECT_EQ(shape.bounding_radius(), r);
}

// Sizes outside [1e-30, 1e30] overflow the volume (r^3) or the second moments (r^5) of a double, or
// underflow them to zero (the fuzzer's reproducers: 1e300 gave an infinite volume, 1e-120 a zero one and
// two such spheres minutes in the octree): refused at once, naming the template and the sub-sphere.
TEST(ClusterShape, SizesADoubleCannotHoldAreRefusedNamingTheSubSphere) {
  const auto error = [](const std::vector<SubSphere>& spheres) -> std::string {
    try {
      ClusterShape(spheres, "huge.clu");
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  for (const double r : {1e300, 1e31, 1e-31, 1e-120}) {
    const std::string e = error({{Vec3::Zero(), 1e-3}, {Vec3(1e-3, 0, 0), r}});
    EXPECT_NE(e.find("huge.clu: sub-sphere 1 needs a radius in [1e-30, 1e30]"), std::string::npos) << r << e;
  }
  EXPECT_NE(error({{Vec3(0, 0, 2e30), 1.0}}).find("sub-sphere 0"), std::string::npos);
  // The bounds themselves are usable sizes: a ball of radius 1e30 or 1e-30 has a finite, positive volume.
  for (const double r : {1e30, 1e-30}) {
    const ClusterShape shape({{Vec3::Zero(), r}}, "edge.clu");
    EXPECT_TRUE(std::isfinite(shape.volume()) && shape.volume() > 0.0) << r;
    EXPECT_TRUE(shape.principal_inertia(1.0).allFinite() && shape.principal_inertia(1.0).minCoeff() > 0.0)
        << r;
  }
}

// Three disjoint balls in an L, in a plane tilted against the input axes, with different radii: the union
// is the sum, so COM and tensor follow exactly from the ball formulas and the parallel-axis theorem.
TEST(ClusterShape, PrincipalAxesOfAnLMatchTheParallelAxisTheorem) {
  const Mat3 tilt = (Eigen::AngleAxisd(0.4, Vec3(1, 2, 3).normalized())).toRotationMatrix();
  const Vec3 shift(2e-3, -1e-3, 0.5e-3);
  const std::vector<SubSphere> spheres = {
      {shift, 3e-3}, {shift + tilt * Vec3(8e-3, 0, 0), 2.5e-3}, {shift + tilt * Vec3(0, 9e-3, 0), 2e-3}};
  double v = 0.0;
  Vec3 first = Vec3::Zero();
  for (const SubSphere& s : spheres) {
    v += ball_volume(s.radius);
    first += ball_volume(s.radius) * s.centre;
  }
  const Vec3 com = first / v;
  Mat3 j = Mat3::Zero();
  for (const SubSphere& s : spheres) {
    const double vi = ball_volume(s.radius);
    const Vec3 y = s.centre - com;
    j += Mat3::Identity() * (0.4 * s.radius * s.radius * vi) +
         vi * (Mat3::Identity() * y.squaredNorm() - y * y.transpose());
  }
  const Eigen::SelfAdjointEigenSolver<Mat3> exact(j);

  const ClusterShape shape(spheres, "L");
  const UnionMassProperties& p = shape.union_properties();
  EXPECT_LE(std::abs(shape.volume() - v), p.volume_bound);
  EXPECT_LE((shape.centre_of_mass() - com).norm(), p.centroid_bound);
  const Vec3 moments = shape.principal_inertia(1.0);
  for (int k = 0; k < 3; ++k) {
    EXPECT_LE(std::abs(moments[k] - exact.eigenvalues()[k]), p.second_moment_bound) << k;
    // Davis-Kahan: an eigenvector turns by at most asin(||dJ|| / gap) when the tensor moves by dJ.
    double gap = std::numeric_limits<double>::infinity();
    for (int m = 0; m < 3; ++m)
      if (m != k) gap = std::min(gap, std::abs(exact.eigenvalues()[k] - exact.eigenvalues()[m]));
    ASSERT_GT(gap, 100.0 * p.second_moment_bound);
    const double sine =
        std::sqrt(std::max(0.0, 1.0 - std::pow(shape.axes().col(k).dot(exact.eigenvectors().col(k)), 2)));
    EXPECT_LE(sine, p.second_moment_bound / (gap - p.second_moment_bound)) << k;
  }
  EXPECT_NEAR(shape.axes().determinant(), 1.0, 1e-12);
  EXPECT_LE((shape.axes().transpose() * shape.axes() - Mat3::Identity()).norm(), 1e-12);
  // The input axes are not principal, so the frame change did something.
  EXPECT_GT(std::abs(j(0, 1)) + std::abs(j(0, 2)) + std::abs(j(1, 2)), 100.0 * p.second_moment_bound);
}

// Integrating again in the body frame must give a centroid at the origin and a diagonal tensor equal to
// the principal moments, within the two integrations' bounds added.
TEST(ClusterShape, BodyFrameTensorIsDiagonal) {
  // Each ball overlaps the first, so the union is not the sum.
  const std::vector<SubSphere> spheres = {{Vec3(0, 0, 0), 4e-3},
                                          {Vec3(5e-3, 2e-3, -1e-3), 3e-3},
                                          {Vec3(-2e-3, 5e-3, 2e-3), 2.5e-3},
                                          {Vec3(3e-3, -3e-3, 4e-3), 2e-3}};
  const ClusterShape shape(spheres, "four");
  const UnionMassProperties& a = shape.union_properties();
  const UnionMassProperties b = union_mass_properties(shape.spheres(), 1e-3, "four in body frame");
  // Not trivial: left in the input frame, the tensor would fail the diagonal check tenfold.
  const double off = std::max(
      {std::abs(a.second_moment(0, 1)), std::abs(a.second_moment(0, 2)), std::abs(a.second_moment(1, 2))});
  ASSERT_GT(off, 10.0 * (a.second_moment_bound + b.second_moment_bound));
  EXPECT_LE(b.centroid.norm(), a.centroid_bound + b.centroid_bound);
  const double tensor_bound = a.second_moment_bound + b.second_moment_bound;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      const double expected = r == c ? shape.principal_inertia(1.0)[r] : 0.0;
      EXPECT_LE(std::abs(b.second_moment(r, c) - expected), tensor_bound) << r << "," << c;
    }
  EXPECT_LE(shape.principal_inertia(1.0)[0], shape.principal_inertia(1.0)[1]);
  EXPECT_LE(shape.principal_inertia(1.0)[1], shape.principal_inertia(1.0)[2]);
  double reach = 0.0;
  for (const SubSphere& s : shape.spheres()) reach = std::max(reach, s.centre.norm() + s.radius);
  EXPECT_EQ(shape.bounding_radius(), reach);
}

TEST(ClusterShape, SummaryNamesTheFigures) {
  const ClusterShape shape({{Vec3(0, 0, 0), 1e-2}}, "one.clu");
  const std::string line = shape.summary(950.0);
  EXPECT_EQ(line.find('\n'), std::string::npos);
  EXPECT_NE(line.find("one.clu: 1 sub-spheres"), std::string::npos) << line;
  EXPECT_NE(line.find("mass 3.9794 g"), std::string::npos) << line;  // 950 * 4/3 pi (1 cm)^3
}

// ---------------------------------------------------------------------------------------------------------
// The .clu reader

std::string error_of(const std::string& text) {
  std::istringstream in(text);
  try {
    parse_cluster_file(in, "bad.clu");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ClusterFile, ReadsCommentsBlankLinesAndHeader) {
  std::istringstream in(
      "# a comment\r\n"
      "\n"
      "bounding_radius 0.0125   # metres\r\n"
      "0 0 0 0.005\n"
      "  +1e-3  -2.5e-3 0.0 2e-3  # trailing comment\n");
  const ClusterFile f = parse_cluster_file(in, "good.clu");
  EXPECT_EQ(f.bounding_radius, 0.0125);
  ASSERT_EQ(f.spheres.size(), 2u);
  EXPECT_EQ(f.spheres[1].centre, Vec3(1e-3, -2.5e-3, 0.0));
  EXPECT_EQ(f.spheres[1].radius, 2e-3);
}

TEST(ClusterFile, FormatReadsBack) {
  ClusterFile f;
  f.bounding_radius = 0.0125;
  f.spheres = {{Vec3(1.234567891e-3, -2e-3, 0.0), 4.5e-3}, {Vec3(0, 0, 0), 1e-2}};
  std::istringstream in(format_cluster_file(f, {"two spheres", "second line"}));
  const ClusterFile back = parse_cluster_file(in, "round.clu");
  ASSERT_EQ(back.spheres.size(), 2u);
  EXPECT_EQ(back.bounding_radius, 0.0125);
  EXPECT_NEAR(back.spheres[0].centre.x(), 1.234567891e-3, 1e-15);
  EXPECT_EQ(back.spheres[0].radius, 4.5e-3);
}

struct BadCase {
  const char* text;
  const char* where;   // "bad.clu:<line>:" or "bad.clu:" for the whole file
  const char* reason;  // substring of the message
};

TEST(ClusterFile, EveryErrorNamesFileLineAndReason) {
  const BadCase cases[] = {
      {"0 0 0 0.001\n0 0 0 -0.002\n", "bad.clu:2: ", "radius must be positive, got -0.002"},
      {"# c\n0 0 0 0\n", "bad.clu:2: ", "radius must be positive, got 0"},
      {"bounding_radius 0.01\n0 0 0 0.005\n0.006 0 0 0.005\n",
       "bad.clu:3: ", "reaches 0.011 m from the origin (|centre| + r), beyond bounding_radius 0.01 m"},
      {"# only comments\n\n", "bad.clu: ", "no sub-spheres"},
      {"", "bad.clu: ", "no sub-spheres"},
      {"bounding_radius 0.01\n", "bad.clu: ", "no sub-spheres"},
      {"0 0 0 0.001\n0 0 abc 0.001\n", "bad.clu:2: ", "cannot read z from 'abc'"},
      {"0 0 0 0.001x\n", "bad.clu:1: ", "cannot read radius from '0.001x'"},
      {"0 0 0.001\n",
       "bad.clu:1: ", "expected a sub-sphere 'x y z r' (4 numbers) or 'bounding_radius R', found 3"},
      {"0 0 0 0.001 7\n", "bad.clu:1: ", "found 5 fields"},
      {"radius 0.01\n", "bad.clu:1: ", "found 2 fields"},
      {"\n\nnan 0 0 0.001\n", "bad.clu:3: ", "x is not finite ('nan')"},
      {"0 inf 0 0.001\n", "bad.clu:1: ", "y is not finite ('inf')"},
      {"0 0 0 1e999\n", "bad.clu:1: ", "radius '1e999' is out of range"},
      {"bounding_radius inf\n0 0 0 1\n", "bad.clu:1: ", "bounding_radius is not finite"},
      {"bounding_radius -1\n0 0 0 1\n", "bad.clu:1: ", "bounding_radius must be positive, got -1"},
      {"bounding_radius 1\nbounding_radius 2\n", "bad.clu:2: ", "bounding_radius is given twice"},
      {"0 0 0 1\nbounding_radius 2\n",
       "bad.clu:2: ", "bounding_radius must come before the first sub-sphere"},
      {"bounding_radius\n", "bad.clu:1: ", "expected 'bounding_radius R' with one number"},
  };
  for (const BadCase& c : cases) {
    const std::string message = error_of(c.text);
    EXPECT_EQ(message.rfind(c.where, 0), 0u) << c.text << " -> " << message;
    EXPECT_NE(message.find(c.reason), std::string::npos) << c.text << " -> " << message;
  }
}

TEST(ClusterFile, SlackOnlyAbsorbsRounding) {
  // 1e-10 R beyond is rounding of a ten-digit file; 1e-5 R is a sphere that does not fit.
  EXPECT_EQ(error_of("bounding_radius 0.01\n0 0 0.005 0.0050000000010\n"), "");
  EXPECT_NE(error_of("bounding_radius 0.01\n0 0 0.005 0.0050001\n"), "");
}

TEST(ClusterFile, ReadingAFileNamesItsPath) {
  const std::filesystem::path path = std::filesystem::temp_directory_path() / "polydem_cluster_test_bad.clu";
  {
    std::ofstream out(path);
    out << "0 0 0 0.001\n0 0 0 -1\n";
  }
  try {
    read_cluster_file(path.string());
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path.string() + ":2: radius must be positive", 0), 0u) << e.what();
  }
  std::filesystem::remove(path);
  EXPECT_THROW(read_cluster_file(path.string()), InputError);
}

// ---------------------------------------------------------------------------------------------------------
// The generator

struct Mesh {
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 3>> triangles;
};

// Cube of half side a, outward counter-clockwise triangles.
Mesh cube(double a) {
  Mesh m;
  for (int k = 0; k < 8; ++k) m.vertices.emplace_back((k & 1) ? a : -a, (k & 2) ? a : -a, (k & 4) ? a : -a);
  m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                 {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}

TEST(SphereFit, OneSphereInACubeIsTheInscribedBall) {
  const Mesh m = cube(5e-3);
  SphereFitSettings settings;
  settings.sphere_count = 1;
  settings.grid_cells = 16;
  const SphereFit fit = fit_spheres_in_convex_mesh(m.vertices, m.triangles, settings, "cube");
  ASSERT_EQ(fit.spheres.size(), 1u);
  EXPECT_LE(fit.spheres[0].centre.norm(), 1e-15);
  EXPECT_NEAR(fit.spheres[0].radius, 5e-3, 1e-15);
  EXPECT_NEAR(fit.polyhedron_volume, 1e-6, 1e-18);
}

TEST(SphereFit, MoreSpheresCoverMoreAndStayInside) {
  const Mesh m = cube(5e-3);
  SphereFitSettings settings;
  settings.sphere_count = 9;
  settings.grid_cells = 24;
  const SphereFit fit = fit_spheres_in_convex_mesh(m.vertices, m.triangles, settings, "cube");
  ASSERT_EQ(fit.spheres.size(), 9u);
  for (const SubSphere& s : fit.spheres)
    EXPECT_LE(s.centre.cwiseAbs().maxCoeff() + s.radius, 5e-3 * (1 + 1e-12));
  const UnionMassProperties one = union_mass_properties({fit.spheres[0]}, 1e-3, "one");
  const UnionMassProperties nine = union_mass_properties(fit.spheres, 1e-3, "nine");
  EXPECT_GT(nine.volume - nine.volume_bound, one.volume + 0.2 * (1e-6 - one.volume));
  EXPECT_LE(nine.volume - nine.volume_bound, 1e-6);
  // Deterministic: the same settings give the same spheres.
  const SphereFit again = fit_spheres_in_convex_mesh(m.vertices, m.triangles, settings, "cube");
  for (std::size_t i = 0; i < fit.spheres.size(); ++i) {
    EXPECT_EQ(fit.spheres[i].centre, again.spheres[i].centre);
    EXPECT_EQ(fit.spheres[i].radius, again.spheres[i].radius);
  }
}

TEST(SphereFit, TooManySpheresIsAnError) {
  const Mesh m = cube(5e-3);
  SphereFitSettings settings;
  settings.sphere_count = 500;  // a 4^3 sample grid has only 64 samples to cover
  settings.grid_cells = 4;
  settings.candidate_stride = 1;
  try {
    fit_spheres_in_convex_mesh(m.vertices, m.triangles, settings, "cube.obj");
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.rfind("cube.obj: cannot place 500 sub-spheres; only ", 0), 0u) << message;
    EXPECT_NE(message.find("ask for fewer spheres or a finer grid"), std::string::npos) << message;
  }
  settings.sphere_count = 2;
  settings.min_radius = 4e-3;  // only the centre has room for such a sphere
  EXPECT_THROW(fit_spheres_in_convex_mesh(m.vertices, m.triangles, settings, "cube.obj"), InputError);
}

TEST(SphereFit, RejectsOpenAndNonConvexMeshes) {
  SphereFitSettings settings;
  settings.sphere_count = 1;
  Mesh open = cube(1.0);
  open.triangles.pop_back();
  EXPECT_THROW(fit_spheres_in_convex_mesh(open.vertices, open.triangles, settings, "open"), InputError);
  Mesh dent = cube(1.0);
  dent.vertices[7] = Vec3(0.1, 0.1, 0.1);  // inside the hull of the other corners: a dent
  try {
    fit_spheres_in_convex_mesh(dent.vertices, dent.triangles, settings, "dent");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("dent: mesh is not convex"), std::string::npos) << e.what();
  }
  Mesh inward = cube(1.0);
  for (auto& t : inward.triangles) std::swap(t[1], t[2]);
  EXPECT_THROW(fit_spheres_in_convex_mesh(inward.vertices, inward.triangles, settings, "inward"), InputError);
}

// ---------------------------------------------------------------------------------------------------------
// The committed templates

TEST(CommittedClusters, LoadWithThePapersSphereCounts) {
  const std::string dir = std::string(POLYDEM_SOURCE_DIR) + "/meshes/";
  const int counts[3] = {30, 20, 10};
  double previous = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    const std::string path = dir + "cls" + std::to_string(k + 1) + ".clu";
    const ClusterFile file = read_cluster_file(path);
    EXPECT_EQ(file.spheres.size(), static_cast<std::size_t>(counts[k])) << path;
    EXPECT_EQ(file.bounding_radius, 0.0125) << path;
    const ClusterShape shape = ClusterShape::load(path);
    EXPECT_EQ(shape.spheres().size(), static_cast<std::size_t>(counts[k])) << path;
    double sum = 0.0;
    for (const SubSphere& s : shape.spheres()) sum += ball_volume(s.radius);
    EXPECT_LT(shape.volume() + shape.union_properties().volume_bound, sum) << path;  // overlaps removed
    EXPECT_LE(shape.volume() - shape.union_properties().volume_bound, ball_volume(0.0125)) << path;
    // Coarser approximations of more angular shapes hold less volume (docs/hoehner2012.md, Particles).
    EXPECT_LT(shape.volume() + shape.union_properties().volume_bound, previous) << path;
    previous = shape.volume() - shape.union_properties().volume_bound;
  }
}

}  // namespace
}  // namespace polydem
