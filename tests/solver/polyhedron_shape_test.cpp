// PolyhedronShape: mass properties against closed forms (relative 1e-12), topology of the paper's three
// shapes, and one rejection per class of bad mesh.
#include "polydem/polyhedron_shape.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "polydem/error.hpp"

namespace polydem {
namespace {

using Tris = std::vector<std::array<int, 3>>;

constexpr double kRel = 1e-12;

// Box [0,a]x[0,b]x[0,c] as 12 outward triangles.
void box_mesh(double a, double b, double c, std::vector<Vec3>& v, Tris& t) {
  v.clear();
  for (int k = 0; k < 8; ++k) v.emplace_back((k & 1) ? a : 0.0, (k & 2) ? b : 0.0, (k & 4) ? c : 0.0);
  t = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
       {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
}

std::string message_of(const std::vector<Vec3>& v, const Tris& t) {
  try {
    PolyhedronShape::from_triangles(v, t, "bad.obj");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

void expect_rel(double value, double expected, const char* what) {
  EXPECT_NEAR(value, expected, kRel * std::abs(expected)) << what;
}

TEST(PolyhedronShape, UnitCubeMassProperties) {
  std::vector<Vec3> v;
  Tris t;
  box_mesh(1, 1, 1, v, t);
  const PolyhedronShape s = PolyhedronShape::from_triangles(v, t, "unit cube");
  expect_rel(s.volume(), 1.0, "volume");
  for (int k = 0; k < 3; ++k) expect_rel(s.unit_principal_inertia()[k], 1.0 / 6.0, "I = (1+1)/12");
  EXPECT_TRUE(s.input_centroid().isApprox(Vec3(0.5, 0.5, 0.5), kRel));
  EXPECT_TRUE(s.input_rotation().isApprox(Mat3::Identity(), 0.0));
  expect_rel(s.bounding_radius(), std::sqrt(3.0) / 2.0, "bounding radius");
  const PolyhedronMass m = s.mass_properties(950.0);
  expect_rel(m.mass, 950.0, "mass");
  expect_rel(m.principal_inertia.x(), 950.0 / 6.0, "inertia for a density");
}

TEST(PolyhedronShape, RotatedShiftedBoxMassPropertiesAndFrame) {
  const double a = 0.3, b = 0.7, c = 1.9;
  std::vector<Vec3> v;
  Tris t;
  box_mesh(a, b, c, v, t);
  const Mat3 r = (Eigen::AngleAxisd(0.4, Vec3(1, 2, 3).normalized()) * Eigen::AngleAxisd(1.1, Vec3::UnitX()))
                     .toRotationMatrix();
  const Vec3 shift(2.0, -1.0, 0.5);
  std::vector<Vec3> moved;
  for (const Vec3& x : v) moved.push_back(r * x + shift);
  const PolyhedronShape s = PolyhedronShape::from_triangles(moved, t, "box");
  expect_rel(s.volume(), a * b * c, "volume");
  // Eigen-solver order is ascending: about the longest axis first.
  const double m = a * b * c;
  const Vec3 expected(m * (a * a + b * b) / 12, m * (a * a + c * c) / 12, m * (b * b + c * c) / 12);
  for (int k = 0; k < 3; ++k) expect_rel(s.unit_principal_inertia()[k], expected[k], "principal moment");
  EXPECT_TRUE(s.input_centroid().isApprox(r * Vec3(a, b, c) / 2 + shift, kRel));
  EXPECT_NEAR(s.input_rotation().determinant(), 1.0, kRel);
  // Mapping the body vertices back gives the file's vertices.
  for (const Vec3& x : s.vertices()) {
    const Vec3 file = s.input_rotation() * x + s.input_centroid();
    double best = 1e300;
    for (const Vec3& y : moved) best = std::min(best, (y - file).norm());
    EXPECT_LT(best, 1e-14 * 4);
  }
  EXPECT_EQ(s.face_count(), 6);
  EXPECT_EQ(s.edge_count(), 12);
  EXPECT_EQ(s.vertex_count(), 8);
}

TEST(PolyhedronShape, RightTetrahedronMassProperties) {
  // Corners 0, a e1, a e2, a e3 (unit density, m = V = a^3/6, centroid (a, a, a)/4). About the centroid
  // int x^2 dV = m a^2 (3/80) and int x y dV = -m a^2/80, so I = m a^2 [[3/40, 1/80, 1/80], ...] with
  // eigenvalues m a^2/16 (twice, transverse) and m a^2/10 (along (1, 1, 1)).
  const double a = 0.8;
  const std::vector<Vec3> v = {Vec3::Zero(), Vec3(a, 0, 0), Vec3(0, a, 0), Vec3(0, 0, a)};
  const Tris t = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  const PolyhedronShape s = PolyhedronShape::from_triangles(v, t, "tetra");
  const double vol = a * a * a / 6;
  expect_rel(s.volume(), vol, "volume");
  EXPECT_TRUE(s.input_centroid().isApprox(Vec3(a, a, a) / 4, kRel));
  const double ma2 = vol * a * a;
  expect_rel(s.unit_principal_inertia()[0], ma2 / 16.0, "transverse moment");
  expect_rel(s.unit_principal_inertia()[1], ma2 / 16.0, "transverse moment");
  expect_rel(s.unit_principal_inertia()[2], ma2 / 10.0, "axial moment");
  EXPECT_NEAR(std::abs(s.input_rotation().col(2).dot(Vec3(1, 1, 1).normalized())), 1.0, kRel);
  EXPECT_EQ(s.face_count(), 4);
  EXPECT_EQ(s.edge_count(), 6);
}

TEST(PolyhedronShape, AdjacencyIsConsistent) {
  std::vector<Vec3> v;
  Tris t;
  box_mesh(1, 2, 3, v, t);
  const PolyhedronShape s = PolyhedronShape::from_triangles(v, t, "box");
  for (int vi = 0; vi < s.vertex_count(); ++vi) {
    EXPECT_EQ(s.vertex_edges(vi).size(), 3u);
    EXPECT_EQ(s.vertex_faces(vi).size(), 3u);
    EXPECT_EQ(s.vertex_neighbours(vi).size(), 3u);
  }
  for (const PolyhedronEdge& e : s.edges()) {
    // faces[0] runs v0 -> v1, so the edge direction cross the face normal points into the face... and
    // both faces contain both ends.
    for (int f : e.faces) {
      const auto loop = s.face_loop(f);
      EXPECT_NE(std::find(loop.begin(), loop.end(), e.vertices[0]), loop.end());
      EXPECT_NE(std::find(loop.begin(), loop.end(), e.vertices[1]), loop.end());
    }
    const auto loop = s.face_loop(e.faces[0]);
    const auto it = std::find(loop.begin(), loop.end(), e.vertices[0]);
    EXPECT_EQ(loop[(it - loop.begin() + 1) % loop.size()], e.vertices[1]);
  }
  for (int f = 0; f < s.face_count(); ++f) {
    const PolyhedronFace& face = s.faces()[f];
    EXPECT_EQ(face.count, 4);
    // Counter-clockwise seen from outside: Newell's vector along the outward normal.
    const auto loop = s.face_loop(f);
    Vec3 area = Vec3::Zero();
    for (std::size_t k = 0; k < loop.size(); ++k)
      area += s.vertices()[loop[k]].cross(s.vertices()[loop[(k + 1) % loop.size()]]);
    EXPECT_GT(area.dot(face.normal), 0.0);
    for (int vi : loop) EXPECT_NEAR(face.normal.dot(s.vertices()[vi]), face.offset, 1e-15);
    // Outward: the centre of mass (origin) is inside.
    EXPECT_GT(face.offset, 0.0);
  }
}

struct PaperShape {
  const char* file;
  int triangles, faces, edges, vertices;
  double volume_ratio;
};

TEST(PolyhedronShape, PaperShapesFromCommittedMeshes) {
  const PaperShape shapes[] = {{"ps1.obj", 112, 64, 120, 58, 0.866},
                               {"ps2.obj", 24, 24, 36, 14, 0.637},
                               {"cube.obj", 12, 6, 12, 8, 0.368}};
  const double r = 0.0125;
  const double sphere = 4.0 / 3.0 * kPi * r * r * r;
  for (const PaperShape& p : shapes) {
    const std::string path = std::string(POLYDEM_SOURCE_DIR) + "/meshes/" + p.file;
    const PolyhedronShape s = PolyhedronShape::read(path);
    EXPECT_EQ(s.triangle_count(), p.triangles) << p.file;
    EXPECT_EQ(s.face_count(), p.faces) << p.file;
    EXPECT_EQ(s.edge_count(), p.edges) << p.file;
    EXPECT_EQ(s.vertex_count(), p.vertices) << p.file;
    // The V / V_sphere column of meshes/README.md, three digits.
    EXPECT_NEAR(s.volume() / sphere, p.volume_ratio, 5e-4) << p.file;
    // Reading A: every vertex on the d = 25 mm sphere, centred, so the bounding radius is d/2.
    EXPECT_NEAR(s.bounding_radius(), r, 1e-15) << p.file;
    for (const Vec3& v : s.vertices()) EXPECT_NEAR(v.norm(), r, 1e-15) << p.file;
    EXPECT_LT(s.input_centroid().norm(), 1e-17) << p.file;
  }
}

TEST(PolyhedronShape, ReadsStlWithRepeatedVertices) {
  std::vector<Vec3> v;
  Tris t;
  box_mesh(0.02, 0.01, 0.03, v, t);
  const std::filesystem::path path = std::filesystem::temp_directory_path() / "polydem_box_test.stl";
  {
    std::ofstream out(path);
    out << "solid box\n";
    for (const auto& tri : t) {
      out << " facet normal 0 0 0\n  outer loop\n";
      for (int k : tri) out << "   vertex " << v[k].x() << ' ' << v[k].y() << ' ' << v[k].z() << "\n";
      out << "  endloop\n endfacet\n";
    }
    out << "endsolid box\n";
  }
  const PolyhedronShape s = PolyhedronShape::read(path.string(), 2.0);
  EXPECT_EQ(s.vertex_count(), 8);
  EXPECT_EQ(s.face_count(), 6);
  // STL stores single precision, so compare at that level.
  EXPECT_NEAR(s.volume(), 8 * 0.02 * 0.01 * 0.03, 1e-6 * 8 * 0.02 * 0.01 * 0.03);
  std::filesystem::remove(path);
}

TEST(PolyhedronShape, MergesCoplanarTrianglesAndDropsFlatVertices) {
  // The unit cube's top face split into four triangles around a centre vertex, and the front-top edge
  // split at its midpoint: the centre vertex (one face) and the midpoint (two faces) carry no geometry.
  std::vector<Vec3> v;
  for (int k = 0; k < 8; ++k) v.emplace_back(k & 1, (k >> 1) & 1, (k >> 2) & 1);
  v.emplace_back(0.5, 0.5, 1.0);                                          // 8: top centre
  v.emplace_back(0.5, 0.0, 1.0);                                          // 9: front-top edge midpoint
  const Tris t = {{0, 2, 3}, {0, 3, 1},                                   // bottom
                  {4, 9, 8}, {9, 5, 8}, {5, 7, 8}, {7, 6, 8}, {6, 4, 8},  // top
                  {0, 1, 9}, {0, 9, 4}, {1, 5, 9},                        // front (y = 0)
                  {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  const PolyhedronShape s = PolyhedronShape::from_triangles(v, t, "split cube");
  EXPECT_EQ(s.vertex_count(), 8);
  EXPECT_EQ(s.face_count(), 6);
  EXPECT_EQ(s.edge_count(), 12);
  EXPECT_NEAR(s.volume(), 1.0, kRel);
}

TEST(PolyhedronShape, RejectsOpenMesh) {
  std::vector<Vec3> v;
  Tris t;
  box_mesh(1, 1, 1, v, t);
  t.pop_back();
  EXPECT_EQ(
      message_of(v, t),
      "bad.obj: open mesh: edge 5-7 of triangle 2 is a boundary edge (it belongs to no other triangle)");
}

TEST(PolyhedronShape, RejectsNonManifoldEdge) {
  std::vector<Vec3> v;
  Tris t;
  box_mesh(1, 1, 1, v, t);
  // A fin: a third and fourth triangle on the bottom diagonal 0-3, closed into a flat double sheet.
  v.emplace_back(0.5, 0.5, -1.0);
  t.push_back({0, 3, 8});
  t.push_back({3, 0, 8});
  EXPECT_EQ(message_of(v, t), "bad.obj: non-manifold: edge 0-3 is shared by 4 triangles (first: 0)");
}

TEST(PolyhedronShape, RejectsInconsistentWinding) {
  std::vector<Vec3> v;
  Tris t;
  box_mesh(1, 1, 1, v, t);
  std::swap(t[3][1], t[3][2]);
  EXPECT_EQ(message_of(v, t), "bad.obj: inconsistent winding: triangles 2 and 3 run edge 4-7 the same way");
}

TEST(PolyhedronShape, RejectsInsideOut) {
  std::vector<Vec3> v;
  Tris t;
  box_mesh(1, 1, 1, v, t);
  for (auto& tri : t) std::swap(tri[1], tri[2]);
  EXPECT_EQ(message_of(v, t),
            "bad.obj: inside-out mesh: signed volume -1 m^3 <= 0 (triangles must be counter-clockwise seen "
            "from outside)");
}

TEST(PolyhedronShape, RejectsReflexDihedral) {
  // A cube whose top face is pushed in at the centre: locally concave.
  std::vector<Vec3> v;
  for (int k = 0; k < 8; ++k) v.emplace_back(k & 1, (k >> 1) & 1, (k >> 2) & 1);
  v.emplace_back(0.5, 0.5, 0.8);
  const Tris t = {{0, 2, 3}, {0, 3, 1}, {4, 5, 8}, {5, 7, 8}, {7, 6, 8}, {6, 4, 8}, {0, 1, 5},
                  {0, 5, 4}, {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  EXPECT_EQ(message_of(v, t), "bad.obj: non-convex: reflex dihedral at edge 4-8 between triangles 2 and 5");
}

TEST(PolyhedronShape, RejectsVertexOutsideAFacePlane) {
  // A bipyramid over the star pentagon {5/2}: one shell (V - E + F = 2), every dihedral convex, but the
  // surface winds twice around the axis, so base vertices lie outside other triangles' planes. Only the
  // global test catches it.
  std::vector<Vec3> v;
  for (int k = 0; k < 5; ++k) v.emplace_back(std::cos(4 * kPi * k / 5), std::sin(4 * kPi * k / 5), 0.0);
  v.emplace_back(0, 0, 1);   // 5: top
  v.emplace_back(0, 0, -1);  // 6: bottom
  Tris t;
  for (int k = 0; k < 5; ++k) {
    t.push_back({5, k, (k + 1) % 5});
    t.push_back({6, (k + 1) % 5, k});
  }
  const std::string msg = message_of(v, t);
  EXPECT_EQ(msg.rfind("bad.obj: non-convex: vertex ", 0), 0u) << msg;
  EXPECT_NE(msg.find(" m outside the plane of triangle 0"), std::string::npos) << msg;
}

TEST(PolyhedronShape, MergesAFlatPyramidWithinThePlaneTolerance) {
  std::vector<Vec3> v;
  for (int k = 0; k < 8; ++k) v.emplace_back(k & 1, (k >> 1) & 1, (k >> 2) & 1);
  v.emplace_back(0.5, 0.5, 1.0 + 1e-3);  // a flat pyramid on top: convex, kept
  const Tris t = {{0, 2, 3}, {0, 3, 1}, {4, 5, 8}, {5, 7, 8}, {7, 6, 8}, {6, 4, 8}, {0, 1, 5},
                  {0, 5, 4}, {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  EXPECT_EQ(PolyhedronShape::from_triangles(v, t, "pyramid").face_count(), 9);
  // 1e-8 is below the plane tolerance (1e-6 of the 1.7 m diagonal): the apex is part of the top face, and
  // is dropped with it.
  v[8].z() = 1.0 + 1e-8;
  const PolyhedronShape s = PolyhedronShape::from_triangles(v, t, "flat pyramid");
  EXPECT_EQ(s.vertex_count(), 8);
  EXPECT_EQ(s.face_count(), 6);
}

TEST(PolyhedronShape, RejectsDegenerateTriangle) {
  std::vector<Vec3> v;
  Tris t;
  box_mesh(1, 1, 1, v, t);
  v.emplace_back(0.5, 0.0, 0.0);  // on edge 0-1
  t[5] = {0, 8, 1};               // collinear: zero area
  EXPECT_EQ(message_of(v, t), "bad.obj: triangle 5 is degenerate (zero area)");
  t[5] = {0, 5, 5};  // repeated corner
  EXPECT_EQ(message_of(v, t), "bad.obj: triangle 5 is degenerate (zero area)");
}

TEST(PolyhedronShape, RejectsNearDuplicateVertices) {
  std::vector<Vec3> v;
  Tris t;
  box_mesh(1, 1, 1, v, t);
  v.push_back(v[7] + Vec3(1e-7, 0, 0));  // beyond the weld tolerance (1.7e-9), within 1.7e-6
  t[11] = {1, 8, 5};
  const std::string msg = message_of(v, t);
  EXPECT_EQ(msg.rfind("bad.obj: vertices 7 and 8 (after welding) are 1e-07 m apart", 0), 0u) << msg;
}

TEST(PolyhedronShape, WeldsWithinTolerance) {
  std::vector<Vec3> v;
  Tris t;
  box_mesh(1, 1, 1, v, t);
  v.push_back(v[7] + Vec3(1e-10, 0, 0));  // within the weld tolerance
  t[11] = {1, 8, 5};
  const PolyhedronShape s = PolyhedronShape::from_triangles(v, t, "welded");
  EXPECT_EQ(s.vertex_count(), 8);
  EXPECT_EQ(s.edge_count(), 12);
}

TEST(PolyhedronShape, RejectsGlobalNonConvexity) {
  // Two disjoint tetrahedra: every edge is manifold and every dihedral convex, but V - E + F = 4.
  std::vector<Vec3> v = {Vec3::Zero(), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  Tris t = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  for (int k = 0; k < 4; ++k) v.push_back(v[k] + Vec3(5, 0, 0));
  for (int k = 0; k < 4; ++k) t.push_back({t[k][0] + 4, t[k][1] + 4, t[k][2] + 4});
  EXPECT_EQ(message_of(v, t),
            "bad.obj: the surface is not one closed sphere-like shell (V - E + F = 4, expected 2)");
}

TEST(PolyhedronShape, RejectsUnusedVertexAndBadIndex) {
  std::vector<Vec3> v;
  Tris t;
  box_mesh(1, 1, 1, v, t);
  v.emplace_back(3, 3, 3);
  EXPECT_EQ(message_of(v, t), "bad.obj: vertex 8 is not used by any triangle");
  v.pop_back();
  t[0][2] = 9;
  EXPECT_EQ(message_of(v, t), "bad.obj: triangle 0 refers to missing vertex 9");
}

TEST(PolyhedronShape, ReadNamesTheFile) {
  const std::filesystem::path path = std::filesystem::temp_directory_path() / "polydem_open_test.obj";
  {
    std::ofstream out(path);
    out << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\n";
  }
  try {
    PolyhedronShape::read(path.string());
    ADD_FAILURE() << "accepted an open mesh";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path.string() + ": ", 0), 0u) << e.what();
  }
  std::filesystem::remove(path);
}

// The parallelepiped the common plane's certificate relies on: a box's half edges and inscribed radius
// from the closed form, a sheared box still one, and shapes that are not: the paper's PS1 and PS2, and
// a frustum with a cube's counts (8 vertices, 6 faces, 12 edges) whose top is smaller than its base.
TEST(PolyhedronShape, ParallelepipedOfABoxAShearAndNotOfAFrustum) {
  std::vector<Vec3> v;
  Tris t;
  box_mesh(0.3, 0.7, 1.9, v, t);
  const PolyhedronShape box = PolyhedronShape::from_triangles(v, t, "box");
  const Parallelepiped* p = box.parallelepiped();
  ASSERT_NE(p, nullptr);
  std::vector<double> halves;
  for (const Vec3& e : p->half_edges) halves.push_back(e.norm());
  std::sort(halves.begin(), halves.end());
  expect_rel(halves[0], 0.15, "half edge a/2");
  expect_rel(halves[1], 0.35, "half edge b/2");
  expect_rel(halves[2], 0.95, "half edge c/2");
  expect_rel(p->inner_radius, 0.15, "inscribed radius min/2");
  EXPECT_LT(p->centre.norm(), 1e-15);  // the body frame's origin is the centroid
  EXPECT_LT(p->deviation, 1e-15);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(p->face_normals[k].norm(), 1.0, 1e-15);
    EXPECT_NEAR(p->face_normals[k].dot(p->half_edges[(k + 1) % 3]), 0.0, 1e-15);
    EXPECT_NEAR(p->face_normals[k].dot(p->half_edges[(k + 2) % 3]), 0.0, 1e-15);
  }
  // Sheared: x += 0.5 z. The half-thickness across the faces z = const is still c/2 = 0.95, across
  // x = const faces (normal (1, 0, -0.5)/|.|) it is 0.15 / sqrt(1.25).
  for (Vec3& x : v) x.x() += 0.5 * x.z();
  const PolyhedronShape sheared = PolyhedronShape::from_triangles(v, t, "sheared box");
  ASSERT_NE(sheared.parallelepiped(), nullptr);
  expect_rel(sheared.parallelepiped()->inner_radius, 0.15 / std::sqrt(1.25), "sheared inscribed radius");
  // Frustum: the top face (z = 1) shrunk about its centre.
  box_mesh(1, 1, 1, v, t);
  for (Vec3& x : v)
    if (x.z() > 0.5) x = Vec3(0.5 + 0.6 * (x.x() - 0.5), 0.5 + 0.6 * (x.y() - 0.5), x.z());
  const PolyhedronShape frustum = PolyhedronShape::from_triangles(v, t, "frustum");
  EXPECT_EQ(frustum.vertex_count(), 8);
  EXPECT_EQ(frustum.face_count(), 6);
  EXPECT_EQ(frustum.parallelepiped(), nullptr);
  const std::string meshes = std::string(POLYDEM_SOURCE_DIR) + "/meshes/";
  const PolyhedronShape cube = PolyhedronShape::read(meshes + "cube.obj");
  ASSERT_NE(cube.parallelepiped(), nullptr);
  EXPECT_NEAR(cube.parallelepiped()->inner_radius, 0.0125 / std::sqrt(3.0), 1e-15);
  EXPECT_EQ(PolyhedronShape::read(meshes + "ps1.obj").parallelepiped(), nullptr);
  EXPECT_EQ(PolyhedronShape::read(meshes + "ps2.obj").parallelepiped(), nullptr);
}

}  // namespace
}  // namespace polydem
