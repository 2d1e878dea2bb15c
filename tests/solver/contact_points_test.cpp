// Contact points on the common plane: approach #1 (penetrating vertices) and approach #2 (Höhner's
// refinement), on the configurations of the paper's §3.3 and Fig. 5.
#include "polydem/contact_points.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "polydem/common_plane.hpp"

namespace polydem {
namespace {

const std::string kMeshes = std::string(POLYDEM_SOURCE_DIR) + "/meshes/";

class ContactPoints : public ::testing::Test {
 protected:
  ContactPoints()
      : cube_(PolyhedronShape::read(kMeshes + "cube.obj")),
        big_(PolyhedronShape::read(kMeshes + "cube.obj", 4.0)) {}
  double half() const { return std::abs(cube_.vertices()[0].x()); }
  // Plane by FCP, then points by `method`.
  std::vector<ContactPoint> points(const PolyhedronView& a, const PolyhedronView& b,
                                   ContactPointMethod method, CommonPlane* plane_out = nullptr) {
    const CommonPlane plane = find_common_plane(a, b, CommonPlaneSettings{});
    if (plane_out) *plane_out = plane;
    ContactPointSettings s;
    s.method = method;
    std::vector<ContactPoint> out;
    find_contact_points(a, b, plane, s, scratch_, out);
    for (const ContactPoint& p : out) {
      EXPECT_NEAR(plane.normal.dot(p.position), plane.offset(), 1e-15) << "point off the plane";
      EXPECT_EQ(p.overlap, -plane.gap);
    }
    return out;
  }
  static std::vector<ContactPoint> from(const std::vector<ContactPoint>& all, ContactPointSource source) {
    std::vector<ContactPoint> out;
    for (const ContactPoint& p : all)
      if (p.source == source) out.push_back(p);
    return out;
  }
  static Vec3 mean(const std::vector<ContactPoint>& pts) {
    Vec3 m = Vec3::Zero();
    for (const ContactPoint& p : pts) m += p.position;
    return m / static_cast<double>(pts.size());
  }
  // True when some point lies within tol of x in the plane's tangential directions.
  static bool has_point_near(const std::vector<ContactPoint>& pts, double x, double y, double tol) {
    for (const ContactPoint& p : pts)
      if (std::abs(p.position.x() - x) <= tol && std::abs(p.position.y() - y) <= tol) return true;
    return false;
  }

  PolyhedronShape cube_, big_;
  std::vector<Vec3> sa_, sb_;
  ContactPointScratch scratch_;
};

TEST_F(ContactPoints, SeparatedGivesNone) {
  const double a = half();
  const PolyhedronView va = make_polyhedron_view(cube_, Vec3::Zero(), Mat3::Identity(), sa_);
  const PolyhedronView vb = make_polyhedron_view(cube_, Vec3(0, 0, 2 * a + 1e-6), Mat3::Identity(), sb_);
  EXPECT_TRUE(points(va, vb, ContactPointMethod::kPenetratingVertices).empty());
  EXPECT_TRUE(points(va, vb, ContactPointMethod::kInsideVerticesAndEdgeCrossings).empty());
}

TEST_F(ContactPoints, CubeRestingOnABiggerCubeGivesItsFourCorners) {
  // Small cube B face-down on the top face of the big cube A, well inside it, overlapping by delta.
  const double a = half(), big = 4 * a, delta = 1e-3 * a;
  const Vec3 centre(0.3 * big, -0.2 * big, big + a - delta);
  const PolyhedronView va = make_polyhedron_view(big_, Vec3::Zero(), Mat3::Identity(), sa_);
  const PolyhedronView vb = make_polyhedron_view(cube_, centre, Mat3::Identity(), sb_);
  CommonPlane plane;
  const auto p2 = points(va, vb, ContactPointMethod::kInsideVerticesAndEdgeCrossings, &plane);
  EXPECT_NEAR(plane.gap, -delta, 1e-15 * big);
  ASSERT_EQ(p2.size(), 4u);
  for (double sx : {-1.0, 1.0})
    for (double sy : {-1.0, 1.0})
      EXPECT_TRUE(has_point_near(p2, centre.x() + sx * a, centre.y() + sy * a, 1e-15));
  EXPECT_EQ(from(p2, ContactPointSource::kVertexOfB).size(), 4u);
  // Approach #1: B's own four bottom corners, and A's four top corners, which are beyond the plane too.
  const auto p1 = points(va, vb, ContactPointMethod::kPenetratingVertices);
  const auto own = from(p1, ContactPointSource::kVertexOfB);
  ASSERT_EQ(own.size(), 4u);
  for (double sx : {-1.0, 1.0})
    for (double sy : {-1.0, 1.0})
      EXPECT_TRUE(has_point_near(own, centre.x() + sx * a, centre.y() + sy * a, 1e-15));
  EXPECT_EQ(from(p1, ContactPointSource::kVertexOfA).size(), 4u);
}

// Paper Fig. 5: cube B standing on an equal cube A, side faces flush in y, shifted in x so that B's centre
// of mass is past A's edge (A spans |x| <= a; B's centre is at x = 1.2 a).
class Figure5 : public ContactPoints {
 protected:
  void SetUp() override {
    a_ = half();
    com_ = Vec3(1.2 * a_, 0.0, 2 * a_ - 1e-3 * a_);
    va_ = make_polyhedron_view(cube_, Vec3::Zero(), Mat3::Identity(), sa_);
    vb_ = make_polyhedron_view(cube_, com_, Mat3::Identity(), sb_);
  }
  // Moment about B's centre of mass of the averaged normal force on B (eqs. 7-8: the mean over the
  // points of equal forces k (-g) n, n from A to B), per unit force.
  Vec3 moment_on_b(const std::vector<ContactPoint>& pts, const Vec3& n) const {
    Vec3 m = Vec3::Zero();
    for (const ContactPoint& p : pts) m += (p.position - com_).cross(n);
    return m / static_cast<double>(pts.size());
  }
  double a_ = 0.0;
  Vec3 com_;
  PolyhedronView va_, vb_;
};

TEST_F(Figure5, ApproachOneBalancesTheCube) {
  CommonPlane plane;
  const auto all = points(va_, vb_, ContactPointMethod::kPenetratingVertices, &plane);
  ASSERT_NEAR(plane.normal.z(), 1.0, 1e-15);
  // The paper's reading: the forces on B act at B's own penetrating vertices, its four bottom corners.
  const auto own = from(all, ContactPointSource::kVertexOfB);
  ASSERT_EQ(own.size(), 4u);
  // Two of them hang in the air beyond A's edge (x > a), so the lever arms leave the contact area ...
  int outside = 0;
  for (const ContactPoint& p : own) outside += p.position.x() > a_;
  EXPECT_EQ(outside, 2);
  // ... and their moments about B's centre of mass cancel: the cube does not tip.
  EXPECT_LT(moment_on_b(own, plane.normal).norm(), 1e-15 * a_);
  EXPECT_NEAR(mean(own).x(), com_.x(), 1e-15 * a_);
}

TEST_F(Figure5, ApproachTwoTipsTheCube) {
  CommonPlane plane;
  const auto pts = points(va_, vb_, ContactPointMethod::kInsideVerticesAndEdgeCrossings, &plane);
  // The true contact area is the overlap of the two squares: 0.2 a <= x <= a, |y| <= a. Its four corners
  // are found (B's two corners over A, A's two corners under B, flush in y, so inside within tolerance),
  // each once (the edge crossings at the same corners are merged).
  ASSERT_EQ(pts.size(), 4u);
  for (const ContactPoint& p : pts) {
    EXPECT_GE(p.position.x(), 0.2 * a_ - 1e-15);
    EXPECT_LE(p.position.x(), a_ + 1e-15);
    EXPECT_LE(std::abs(p.position.y()), a_ + 1e-15);
  }
  for (double x : {0.2 * a_, a_})
    for (double y : {-a_, a_}) EXPECT_TRUE(has_point_near(pts, x, y, 1e-15)) << x << " " << y;
  // The mean point lies under the support, 0.6 a short of the centre of mass, so the averaged normal
  // force has a moment about +y on B: it rotates B's far side (+x) down, over A's edge.
  EXPECT_NEAR(mean(pts).x(), 0.6 * a_, 1e-15);
  const Vec3 m = moment_on_b(pts, plane.normal);
  EXPECT_NEAR(m.y(), 0.6 * a_, 1e-15);
  EXPECT_NEAR(m.x(), 0.0, 1e-15);
  EXPECT_NEAR(m.z(), 0.0, 1e-15);
}

TEST_F(ContactPoints, CrossedEdgesGiveOnePoint) {
  // A's top edge along x, B's bottom edge along y, overlapping by delta: both edges are relevant (their
  // ends are beyond the plane) but no vertex is inside the other body; the crossing is the contact.
  const double a = half(), d = a * std::sqrt(2.0), delta = 1e-3 * a;
  const Mat3 ra = Eigen::AngleAxisd(kPi / 4, Vec3::UnitX()).toRotationMatrix();
  const Mat3 rb = Eigen::AngleAxisd(kPi / 4, Vec3::UnitY()).toRotationMatrix();
  // A's edge runs along x at y = -0.2 a, B's along y at x = 0.1 a: the crossing is at (0.1 a, -0.2 a), away
  // from both centres and both edge midpoints.
  const Vec3 offset(0.1 * a, -0.2 * a, 0.0);
  const PolyhedronView va = make_polyhedron_view(cube_, Vec3(0.3 * a, -0.2 * a, -d), ra, sa_);
  const PolyhedronView vb = make_polyhedron_view(cube_, Vec3(0.1 * a, 0.25 * a, d - delta), rb, sb_);
  CommonPlane plane;
  const auto p2 = points(va, vb, ContactPointMethod::kInsideVerticesAndEdgeCrossings, &plane);
  EXPECT_NEAR(plane.gap, -delta, 1e-15 * a);
  ASSERT_EQ(p2.size(), 1u);
  EXPECT_EQ(p2[0].source, ContactPointSource::kEdgeCrossing);
  EXPECT_NEAR(p2[0].position.x(), offset.x(), 1e-15);
  EXPECT_NEAR(p2[0].position.y(), offset.y(), 1e-15);
  // Approach #1: the two ends of each edge, all far from the contact.
  const auto p1 = points(va, vb, ContactPointMethod::kPenetratingVertices);
  EXPECT_EQ(from(p1, ContactPointSource::kVertexOfA).size(), 2u);
  EXPECT_EQ(from(p1, ContactPointSource::kVertexOfB).size(), 2u);
}

TEST_F(ContactPoints, CornerOnAFaceGivesOnePoint) {
  // B corner-down on the top face of the big cube A.
  const double big = 4 * half(), r = cube_.bounding_radius(), delta = 1e-3 * r;
  const Mat3 corner_down =
      Quat::FromTwoVectors(Vec3(-1, -1, -1).normalized(), -Vec3::UnitZ()).toRotationMatrix() *
      Eigen::AngleAxisd(0.3, Vec3(1, 1, 1).normalized()).toRotationMatrix();
  const Vec3 centre(0.2 * big, 0.1 * big, big + r - delta);
  const PolyhedronView va = make_polyhedron_view(big_, Vec3::Zero(), Mat3::Identity(), sa_);
  const PolyhedronView vb = make_polyhedron_view(cube_, centre, corner_down, sb_);
  CommonPlane plane;
  const auto p2 = points(va, vb, ContactPointMethod::kInsideVerticesAndEdgeCrossings, &plane);
  EXPECT_NEAR(plane.gap, -delta, 1e-15 * big);
  ASSERT_EQ(p2.size(), 1u);
  EXPECT_EQ(p2[0].source, ContactPointSource::kVertexOfB);
  EXPECT_NEAR(p2[0].position.x(), centre.x(), 1e-15);
  EXPECT_NEAR(p2[0].position.y(), centre.y(), 1e-15);
  // Approach #1 adds A's four top corners (beyond the plane by delta/2, far from the contact).
  const auto p1 = points(va, vb, ContactPointMethod::kPenetratingVertices);
  EXPECT_EQ(from(p1, ContactPointSource::kVertexOfB).size(), 1u);
  EXPECT_EQ(from(p1, ContactPointSource::kVertexOfA).size(), 4u);
}

TEST_F(ContactPoints, ScratchAndOutputAreReused) {
  const double a = half();
  const PolyhedronView va = make_polyhedron_view(big_, Vec3::Zero(), Mat3::Identity(), sa_);
  const PolyhedronView vb =
      make_polyhedron_view(cube_, Vec3(0, 0, 4 * a + a - 1e-4 * a), Mat3::Identity(), sb_);
  const CommonPlane plane = find_common_plane(va, vb, CommonPlaneSettings{});
  std::vector<ContactPoint> out;
  out.reserve(16);
  ContactPointSettings s;
  find_contact_points(va, vb, plane, s, scratch_, out);
  const ContactPoint* data = out.data();
  const char* flags = scratch_.candidate_a.data();
  find_contact_points(va, vb, plane, s, scratch_, out);
  EXPECT_EQ(out.data(), data);
  EXPECT_EQ(scratch_.candidate_a.data(), flags);
  EXPECT_EQ(out.size(), 4u);
}

// The candidates are found by a flood fill from the plane's extreme vertices (contact_points.cpp,
// vertices_beyond); a plane without them (vertex indices -1) takes the scan of every vertex. Both must
// give the same points in the same order, for both approaches, on random overlapping pairs of the
// paper's three shapes (a flood fill that missed a candidate would drop or reorder a point).
TEST(ContactPointCandidates, FloodFillFindsWhatTheScanFinds) {
  const std::vector<PolyhedronShape> shapes = {PolyhedronShape::read(kMeshes + "ps1.obj"),
                                               PolyhedronShape::read(kMeshes + "ps2.obj"),
                                               PolyhedronShape::read(kMeshes + "cube.obj")};
  ContactPointScratch scratch;
  std::vector<ContactPoint> filled, scanned;
  std::uint64_t state = 12345;
  auto uniform = [&] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state >> 11) * 0x1.0p-53;
  };
  auto rotation = [&] {
    return Eigen::Quaterniond(uniform() - 0.5, uniform() - 0.5, uniform() - 0.5, uniform() - 0.5)
        .normalized()
        .toRotationMatrix();
  };
  int compared = 0, points = 0;
  for (int k = 0; k < 600; ++k) {
    const PolyhedronShape& a = shapes[k % 3];
    const PolyhedronShape& b = shapes[(k / 3) % 3];
    std::vector<Vec3> sa, sb;
    const Vec3 pa(0.2 * uniform(), 0.1 * uniform(), 0.4 * uniform());
    const Vec3 dir = Vec3(uniform() - 0.5, uniform() - 0.5, uniform() - 0.5).normalized();
    const Vec3 pb = pa + (0.6 + 0.4 * uniform()) * (a.bounding_radius() + b.bounding_radius()) * dir;
    const PolyhedronView va = make_polyhedron_view(a, pa, rotation(), sa);
    const PolyhedronView vb = make_polyhedron_view(b, pb, rotation(), sb);
    const CommonPlane plane = find_common_plane(va, vb, CommonPlaneSettings{});
    if (!(plane.gap < 0.0)) continue;
    CommonPlane bare = plane;
    bare.vertex_a = bare.vertex_b = -1;
    for (ContactPointMethod m :
         {ContactPointMethod::kPenetratingVertices, ContactPointMethod::kInsideVerticesAndEdgeCrossings}) {
      ContactPointSettings settings;
      settings.method = m;
      find_contact_points(va, vb, plane, settings, scratch, filled);
      find_contact_points(va, vb, bare, settings, scratch, scanned);
      ASSERT_EQ(filled.size(), scanned.size()) << "pair " << k;
      for (std::size_t i = 0; i < filled.size(); ++i) {
        EXPECT_TRUE(filled[i].position == scanned[i].position && filled[i].source == scanned[i].source &&
                    filled[i].feature_a == scanned[i].feature_a &&
                    filled[i].feature_b == scanned[i].feature_b)
            << "pair " << k << " point " << i;
      }
      points += static_cast<int>(filled.size());
    }
    ++compared;
  }
  EXPECT_GT(compared, 200);
  std::printf("contact point candidates: %d overlapping pairs, %d points, flood fill = scan\n", compared,
              points);
}

}  // namespace
}  // namespace polydem
