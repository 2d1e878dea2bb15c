// Common plane search against an exact brute force on random convex pairs, the separation step, and
// degenerate configurations. The brute force and why it is exact: common_plane_brute_force.hpp.
#include "polydem/common_plane.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "common_plane_brute_force.hpp"
#include "polydem/random.hpp"

namespace polydem {
namespace {

using Tris = std::vector<std::array<int, 3>>;

const std::string kMeshes = std::string(POLYDEM_SOURCE_DIR) + "/meshes/";

// Tolerance on FCP's gap against the brute force, relative to r_A + r_B: both evaluate g with the same
// arithmetic at normals built from the same features, so they agree to rounding.
constexpr double kFcpTolerance = 1e-10;

// Convex hull of points in general position by brute force: (i, j, k) is a face when every other point
// lies strictly on one side. Unused (interior) points are dropped.
PolyhedronShape random_hull(SplitMix64& rng, double size) {
  const int n = 6 + static_cast<int>(rng.uniform() * 11);
  const Vec3 axes = three_draws<Vec3>([&] { return rng.uniform(0.5, 1.5); });
  std::vector<Vec3> p;
  for (int i = 0; i < n; ++i) p.push_back(size * gaussian3(rng).cwiseProduct(axes));
  Tris t;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      for (int k = j + 1; k < n; ++k) {
        const Vec3 nn = (p[j] - p[i]).cross(p[k] - p[i]);
        int pos = 0, neg = 0;
        for (int m = 0; m < n; ++m) {
          if (m == i || m == j || m == k) continue;
          (nn.dot(p[m] - p[i]) > 0 ? pos : neg)++;
        }
        if (pos == 0) t.push_back({i, j, k});
        if (neg == 0) t.push_back({i, k, j});
      }
  std::vector<int> index(n, -1);
  std::vector<Vec3> used;
  for (auto& tri : t)
    for (int& v : tri) {
      if (index[v] < 0) {
        index[v] = static_cast<int>(used.size());
        used.push_back(p[v]);
      }
      v = index[v];
    }
  return PolyhedronShape::from_triangles(used, t, "random hull");
}

// A random affine image (anisotropic scale between rotations) of a shape: still convex, faces stay planar.
PolyhedronShape random_affine(const PolyhedronShape& s, SplitMix64& rng) {
  const Mat3 m = random_rotation(rng) *
                 three_draws<Vec3>([&] { return rng.uniform(0.6, 1.4); }).asDiagonal() * random_rotation(rng);
  std::vector<Vec3> v;
  for (const Vec3& x : s.vertices()) v.push_back(m * x);
  Tris t;
  for (int f = 0; f < s.face_count(); ++f) {
    const auto loop = s.face_loop(f);
    for (std::size_t k = 1; k + 1 < loop.size(); ++k) t.push_back({loop[0], loop[k], loop[k + 1]});
  }
  return PolyhedronShape::from_triangles(v, t, "affine " + s.label());
}

enum class Placement { kSeparated, kTouching, kOverlapping };

PolyhedronShape random_shape(SplitMix64& rng, const std::vector<PolyhedronShape>& paper) {
  const double pick = rng.uniform();
  if (pick < 0.5) return random_hull(rng, 0.006);
  return random_affine(paper[static_cast<int>(rng.uniform() * 3)], rng);
}

struct Stats {
  int pairs = 0, fcp_fail = 0;
  double fcp_max_err = 0.0, cundall_max_err = 0.0;
  long fcp_iterations = 0;
  int fcp_max_iterations = 0;
  long separation_rounds = 0;
  int hist[5] = {0, 0, 0, 0, 0};
  long cundall_iterations = 0;
  double fcp_seconds = 0.0, cundall_seconds = 0.0, brute_seconds = 0.0;
};

class CommonPlaneRandom : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    paper_ = new std::vector<PolyhedronShape>{PolyhedronShape::read(kMeshes + "ps1.obj"),
                                              PolyhedronShape::read(kMeshes + "ps2.obj"),
                                              PolyhedronShape::read(kMeshes + "cube.obj")};
  }
  static void TearDownTestSuite() { delete paper_; }
  static std::vector<PolyhedronShape>* paper_;
};
std::vector<PolyhedronShape>* CommonPlaneRandom::paper_ = nullptr;

// Runs `count` random pairs of one placement class, checking FCP (cold start) and, where the brief's
// stated tolerance applies, Cundall against the brute force.
void run_random(Placement placement, int count, std::uint64_t first_seed,
                const std::vector<PolyhedronShape>& paper, bool warm, Stats& st) {
  using Clock = std::chrono::steady_clock;
  CommonPlaneSettings fcp;
  CommonPlaneSettings cun;
  cun.method = CommonPlaneMethod::kCundall;
  for (int k = 0; k < count; ++k) {
    const std::uint64_t seed = first_seed + k;
    SplitMix64 rng(seed);
    const PolyhedronShape a = random_shape(rng, paper), b = random_shape(rng, paper);
    const Mat3 ra = random_rotation(rng), rb = random_rotation(rng);
    const Vec3 pa = 0.01 * gaussian3(rng);
    const Vec3 u = random_unit(rng);
    const double scale = a.bounding_radius() + b.bounding_radius();
    std::vector<Vec3> sa, sb;
    PolyhedronView va = make_polyhedron_view(a, pa, ra, sa);
    // g(u) at B's centre pa: linear in the distance s along u.
    PolyhedronView vb = make_polyhedron_view(b, pa, rb, sb);
    const double g_at_zero = common_plane_gap(va, vb, u);
    double target = 0.0;
    switch (placement) {
      case Placement::kSeparated:
        target = rng.uniform(0.002, 0.3) * scale;
        break;
      case Placement::kOverlapping:
        target = -rng.uniform(0.0005, 0.03) * scale;
        break;
      case Placement::kTouching:
        target = rng.uniform(-0.02, 0.1) * scale;
        break;
    }
    Vec3 pb = pa + (target - g_at_zero) * u;
    vb = make_polyhedron_view(b, pb, rb, sb);
    BruteForce bf = brute_force(va, vb);
    if (placement == Placement::kOverlapping) {
      for (int round = 0; bf.gap >= 0.0 && round < 20; ++round) {
        pb -= (bf.gap + rng.uniform(0.0005, 0.03) * scale) * bf.normal;
        vb = make_polyhedron_view(b, pb, rb, sb);
        bf = brute_force(va, vb);
      }
    }
    if (placement == Placement::kTouching) {
      pb -= bf.gap * bf.normal;
      vb = make_polyhedron_view(b, pb, rb, sb);
      const auto t0 = Clock::now();
      bf = brute_force(va, vb);
      st.brute_seconds += std::chrono::duration<double>(Clock::now() - t0).count();
      // The shift along the optimal axis makes the pair touch: the best gap is now zero.
      ASSERT_NEAR(bf.gap, 0.0, 1e-12 * scale) << "seed " << seed;
    }
    ASSERT_GE(bf.gap, bf.dense_gap - 1e-15 * scale) << "brute force missed a normal, seed " << seed;
    if (placement == Placement::kSeparated) {
      ASSERT_GT(bf.gap, 0.0) << "seed " << seed;
    }
    if (placement == Placement::kOverlapping) {
      ASSERT_LT(bf.gap, 0.0) << "seed " << seed;
    }

    CommonPlaneWarmStart ws;
    if (warm) {
      // A persisting contact: last step's normal, a little off (1 degree about a random axis).
      ws.normal = Eigen::AngleAxisd(kPi / 180.0, random_unit(rng)) * bf.normal;
      ws.gap = bf.gap;
    }
    const auto t0 = Clock::now();
    const CommonPlane cp = find_common_plane(va, vb, fcp, warm ? &ws : nullptr);
    st.fcp_seconds += std::chrono::duration<double>(Clock::now() - t0).count();
    const double err = bf.gap - cp.gap;
    ++st.pairs;
    st.fcp_max_err = std::max(st.fcp_max_err, std::abs(err) / scale);
    st.fcp_iterations += cp.iterations;
    st.fcp_max_iterations = std::max(st.fcp_max_iterations, cp.iterations);
    st.separation_rounds += cp.separation_rounds;
    EXPECT_TRUE(cp.normal.allFinite() && std::isfinite(cp.gap) && cp.point.allFinite()) << "seed " << seed;
    EXPECT_NEAR(cp.normal.norm(), 1.0, 1e-14) << "seed " << seed;
    EXPECT_NEAR(cp.gap, common_plane_gap(va, vb, cp.normal), 1e-15 * scale) << "seed " << seed;
    if (std::abs(err) > kFcpTolerance * scale) {
      ++st.fcp_fail;
      ADD_FAILURE() << "FCP gap " << cp.gap << " vs brute force " << bf.gap << " (err " << err / scale
                    << " of r_A + r_B) after " << cp.iterations << " rounds, seed " << seed;
    }
    const auto t1 = Clock::now();
    const CommonPlane cc = find_common_plane(va, vb, cun, warm ? &ws : nullptr);
    st.cundall_seconds += std::chrono::duration<double>(Clock::now() - t1).count();
    const double cerr = (bf.gap - cc.gap) / scale;
    st.cundall_max_err = std::max(st.cundall_max_err, cerr);
    EXPECT_GE(cerr, -1e-15) << "Cundall beat the exact optimum, seed " << seed;
    // A hill climb never ends below where it started.
    const Vec3 start = warm ? ws.normal : Vec3((vb.position - va.position).normalized());
    EXPECT_GE(cc.gap, common_plane_gap(va, vb, start)) << "Cundall went downhill, seed " << seed;
    EXPECT_TRUE(cc.normal.allFinite() && std::isfinite(cc.gap)) << "seed " << seed;
    for (int q = 0; q < 5; ++q)
      if (cerr > std::pow(10.0, -2.0 * q - 2)) ++st.hist[q];
    st.cundall_iterations += cc.iterations;
  }
}

void print(const char* what, const Stats& st) {
  std::printf(
      "%s: %d pairs, FCP max |err| %.2e (r_A+r_B), mean rounds %.2f, max %d, mean separation rounds %.2f, "
      "%.1f us/query; Cundall max err %.2e, %.1f us/query\n",
      what, st.pairs, st.fcp_max_err, double(st.fcp_iterations) / st.pairs, st.fcp_max_iterations,
      double(st.separation_rounds) / st.pairs, 1e6 * st.fcp_seconds / st.pairs, st.cundall_max_err,
      1e6 * st.cundall_seconds / st.pairs);
  std::printf("  Cundall err > 1e-2: %d, >1e-4: %d, >1e-6: %d, >1e-8 %d, >1e-10 %d; mean rounds %.1f\n",
              st.hist[0], st.hist[1], st.hist[2], st.hist[3], st.hist[4],
              double(st.cundall_iterations) / st.pairs);
}

TEST_F(CommonPlaneRandom, SeparatedPairsNewContact) {
  Stats st;
  run_random(Placement::kSeparated, 400, 1000, *paper_, false, st);
  print("separated, cold", st);
  EXPECT_EQ(st.fcp_fail, 0);
}

TEST_F(CommonPlaneRandom, TouchingPairsNewContact) {
  Stats st;
  run_random(Placement::kTouching, 300, 2000, *paper_, false, st);
  print("touching, cold", st);
  EXPECT_EQ(st.fcp_fail, 0);
}

TEST_F(CommonPlaneRandom, OverlappingPairsNewContact) {
  Stats st;
  run_random(Placement::kOverlapping, 400, 3000, *paper_, false, st);
  print("overlapping, cold", st);
  EXPECT_EQ(st.fcp_fail, 0);
}

TEST_F(CommonPlaneRandom, OverlappingPairsWarmStart) {
  Stats st;
  run_random(Placement::kOverlapping, 300, 4000, *paper_, true, st);
  print("overlapping, warm", st);
  EXPECT_EQ(st.fcp_fail, 0);
}

// A persisting contact over one step: the previous plane (with the cached extreme vertices and candidate
// of warm_start()) after both bodies moved and turned by `step` (a step at 1 m/s and 10 rad/s with dt =
// 1e-5 s is 1e-5 m and 1e-4 rad). The warm result must match the cold one and the brute force within
// kFcpTolerance, whatever the cache holds: also with the cache of another pair (wrong but valid indices),
// with normal and gap only, and with fcp_warm_rounds = 0.
void run_warm_equals_cold(int count, std::uint64_t first_seed, const std::vector<PolyhedronShape>& paper,
                          double step_length, double step_angle) {
  int fails = 0;
  long rounds_cached = 0, rounds_plain = 0;
  CommonPlaneWarmStart other;
  for (int k = 0; k < count; ++k) {
    const std::uint64_t seed = first_seed + k;
    SplitMix64 rng(seed);
    const PolyhedronShape a = random_shape(rng, paper), b = random_shape(rng, paper);
    const double scale = a.bounding_radius() + b.bounding_radius();
    Mat3 ra = random_rotation(rng), rb = random_rotation(rng);
    Vec3 pa = 0.01 * gaussian3(rng);
    std::vector<Vec3> sa, sb;
    const PolyhedronView va0 = make_polyhedron_view(a, pa, ra, sa);
    PolyhedronView vb0 = make_polyhedron_view(b, pa, rb, sb);
    const Vec3 u = random_unit(rng);
    Vec3 pb = pa + (-rng.uniform(0.0, 0.03) * scale - common_plane_gap(va0, vb0, u)) * u;
    vb0 = make_polyhedron_view(b, pb, rb, sb);
    const CommonPlane previous = find_common_plane(va0, vb0, CommonPlaneSettings{});
    // One step later.
    ra = Eigen::AngleAxisd(step_angle, random_unit(rng)).toRotationMatrix() * ra;
    rb = Eigen::AngleAxisd(step_angle, random_unit(rng)).toRotationMatrix() * rb;
    pa += step_length * random_unit(rng);
    pb += step_length * random_unit(rng);
    const PolyhedronView va = make_polyhedron_view(a, pa, ra, sa);
    const PolyhedronView vb = make_polyhedron_view(b, pb, rb, sb);
    const BruteForce bf = brute_force(va, vb, 0);
    const CommonPlane cold = find_common_plane(va, vb, CommonPlaneSettings{});
    const CommonPlaneWarmStart cached = warm_start(previous);
    const CommonPlaneWarmStart plain{previous.normal, previous.gap};
    const CommonPlaneWarmStart foreign{previous.normal, previous.gap,  other.vertex_a, other.vertex_b,
                                       other.feature,   other.index_a, other.index_b};
    other = cached;
    CommonPlaneSettings paper_path;  // warm overlapping pairs through the separation step, as new ones
    paper_path.fcp_warm_rounds = 0;
    int variant = 0;
    for (const CommonPlaneWarmStart* ws : {&cached, &plain, &foreign, &cached}) {
      const CommonPlane hot =
          find_common_plane(va, vb, variant == 3 ? paper_path : CommonPlaneSettings{}, ws);
      EXPECT_NEAR(hot.gap, common_plane_gap(va, vb, hot.normal), 1e-15 * scale) << "seed " << seed;
      if (std::abs(hot.gap - cold.gap) > kFcpTolerance * scale ||
          std::abs(hot.gap - bf.gap) > kFcpTolerance * scale) {
        ++fails;
        ADD_FAILURE() << "warm (variant " << variant << ") " << hot.gap << " vs cold " << cold.gap
                      << " vs brute force " << bf.gap << ", seed " << seed;
      }
      if (variant == 0) rounds_cached += hot.iterations;
      if (variant == 1) rounds_plain += hot.iterations;
      ++variant;
    }
  }
  std::printf(
      "warm = cold over a step of %.1e m, %.1e rad: %d pairs, mean rounds %.2f cached, %.2f normal+gap\n",
      step_length, step_angle, count, double(rounds_cached) / count, double(rounds_plain) / count);
  EXPECT_EQ(fails, 0);
}

TEST_F(CommonPlaneRandom, WarmStartAfterAStepEqualsCold) {
  run_warm_equals_cold(400, 5000, *paper_, 1e-5, 1e-4);
}

TEST_F(CommonPlaneRandom, WarmStartAfterALargeStepEqualsCold) {
  // Ten times a 25 mm body's overlap budget per step: the features change and the cache is stale.
  run_warm_equals_cold(300, 6000, *paper_, 5e-4, 5e-2);
}

// Moves B (at pb, turned rb) along the plane's normal until the common plane of A (va0) and B overlaps
// by `overlap` (a few moves: the normal turns), and returns that plane as a warm start; sb holds B's
// vertices.
CommonPlaneWarmStart press_to_overlap(const PolyhedronView& va0, const PolyhedronShape& b, const Mat3& rb,
                                      double overlap, const CommonPlaneSettings& settings, Vec3& pb,
                                      std::vector<Vec3>& sb) {
  for (int move = 0; move < 4; ++move) {
    const PolyhedronView vb0 = make_polyhedron_view(b, pb, rb, sb);
    const CommonPlane cp = find_common_plane(va0, vb0, settings);
    pb += (-overlap - cp.gap) * cp.normal;
  }
  return warm_start(find_common_plane(va0, make_polyhedron_view(b, pb, rb, sb), settings));
}

// A warm pair one small step after its previous plane: A and B turned at random, B touching A along a
// random direction from `origin`, pressed to an overlap of up to 1 % of r_A + r_B, its plane kept as the
// warm start, then one step at 1 m/s and 10 rad/s with dt = 1e-5 s. The views read sa, sb.
struct WarmPair {
  std::vector<Vec3> sa, sb;
  PolyhedronView va, vb;
  CommonPlaneWarmStart warm;
};
void make_warm_pair(SplitMix64& rng, const PolyhedronShape& a, const PolyhedronShape& b, const Vec3& origin,
                    const CommonPlaneSettings& settings, WarmPair& w) {
  const double scale = a.bounding_radius() + b.bounding_radius();
  Mat3 ra = random_rotation(rng), rb = random_rotation(rng);
  const Vec3 pa = origin + 0.01 * gaussian3(rng);
  const PolyhedronView va0 = make_polyhedron_view(a, pa, ra, w.sa);
  const PolyhedronView vb0 = make_polyhedron_view(b, pa, rb, w.sb);
  const Vec3 u = random_unit(rng);
  Vec3 pb = pa + (-common_plane_gap(va0, vb0, u)) * u;  // touching along u, apart along the CP
  const double overlap = rng.uniform(0.0, 0.01) * scale;
  w.warm = press_to_overlap(va0, b, rb, overlap, settings, pb, w.sb);
  ra = Eigen::AngleAxisd(1e-4, random_unit(rng)).toRotationMatrix() * ra;
  pb += 1e-5 * random_unit(rng);
  w.va = make_polyhedron_view(a, pa, ra, w.sa);
  w.vb = make_polyhedron_view(b, pb, rb, w.sb);
}

// Every field of two planes bit for bit (and the rounds taken, with `iterations`).
bool same_plane(const CommonPlane& on, const CommonPlane& off, bool iterations = false) {
  return on.normal == off.normal && on.gap == off.gap && on.point == off.point &&
         on.vertex_a == off.vertex_a && on.vertex_b == off.vertex_b && on.feature == off.feature &&
         on.index_a == off.index_a && on.index_b == off.index_b &&
         (!iterations || on.iterations == off.iterations);
}

// The inscribed-ball certificate skips the confirming round of a warm overlapping pair only where the
// round would have settled: with it on and off, every field of the plane must be bit for bit the same
// (the solver's state hashes rest on that), on paper shapes, their affine images and random hulls at
// resting overlaps (up to 1 % of r_A + r_B) one small step after the previous plane. Where it fires
// the plane must also be the global optimum, which the brute force checks independently. And it must
// fire often enough to matter: a certificate that never holds would pass the first check vacuously.
TEST_F(CommonPlaneRandom, BallCertificateGivesTheRoundsAnswer) {
  const int count = 600;
  int certified = 0, overlapping = 0;
  CommonPlaneSettings with, without;
  without.fcp_ball_certificate = false;
  // The other certificates are off in both, so that this one is what differs.
  with.fcp_parallelepiped_certificate = without.fcp_parallelepiped_certificate = false;
  with.fcp_swept_ball_certificate = without.fcp_swept_ball_certificate = false;
  for (int k = 0; k < count; ++k) {
    const std::uint64_t seed = 7000 + k;
    SplitMix64 rng(seed);
    const PolyhedronShape a = random_shape(rng, *paper_), b = random_shape(rng, *paper_);
    const double scale = a.bounding_radius() + b.bounding_radius();
    WarmPair pair;
    make_warm_pair(rng, a, b, Vec3::Zero(), with, pair);
    const PolyhedronView& va = pair.va;
    const PolyhedronView& vb = pair.vb;
    const CommonPlane on = find_common_plane(va, vb, with, &pair.warm);
    const CommonPlane off = find_common_plane(va, vb, without, &pair.warm);
    EXPECT_FALSE(off.certified);
    EXPECT_TRUE(same_plane(on, off)) << "seed " << seed << ": gap " << on.gap << " vs " << off.gap;
    if (on.gap < 0.0) ++overlapping;
    if (!on.certified) continue;
    ++certified;
    const BruteForce bf = brute_force(va, vb, 0);
    EXPECT_LE(bf.gap, on.gap + 1e-12 * scale) << "certified but not the best plane, seed " << seed;
  }
  std::printf("ball certificate: %d of %d warm pairs (%d overlapping) settled without a round\n", certified,
              count, overlapping);
  EXPECT_GT(certified, overlapping / 5);
}

// The parallelepiped certificate, like the ball certificate, may only skip a round that would have
// settled: on and off, every field of the plane must be bit for bit the same, for pairs of cubes, boxes
// and sheared boxes (affine images of the cube) at resting overlaps one small step after the previous
// plane, with a PS2 in a fifth of the pairs (where it must never fire). Where it fires the plane must be
// the brute force's optimum. It must fire for most overlapping box pairs, edge-edge contacts among them
// (those the ball certificate cannot settle), at the origin and 0.3 m from it along each axis (0.52 m
// away, where a hopper's bed lies), and never 1 km from the origin, where the rounding of the coordinates
// exceeds the tie tolerance it has to stay within.
TEST_F(CommonPlaneRandom, ParallelepipedCertificateGivesTheRoundsAnswer) {
  const int count = 500;
  CommonPlaneSettings with, without;
  without.fcp_parallelepiped_certificate = false;
  // The swept ball's is off in both; the ball's may fire in both.
  with.fcp_swept_ball_certificate = without.fcp_swept_ball_certificate = false;
  const PolyhedronShape& cube = (*paper_)[2];
  const PolyhedronShape& ps2 = (*paper_)[1];
  for (const double origin : {0.0, 0.3, 1000.0}) {
    int fired = 0, fired_edge_edge = 0, boxes_overlapping = 0, fired_ps2 = 0;
    for (int k = 0; k < count; ++k) {
      const std::uint64_t seed = 9000 + k;
      SplitMix64 rng(seed);
      auto pick = [&]() {
        const double u = rng.uniform();
        return u < 0.4 ? cube : u < 0.8 ? random_affine(cube, rng) : ps2;
      };
      const PolyhedronShape a = pick(), b = pick();
      const bool boxes = a.parallelepiped() && b.parallelepiped();
      const double scale = a.bounding_radius() + b.bounding_radius();
      WarmPair pair;
      make_warm_pair(rng, a, b, Vec3::Constant(origin), with, pair);
      const PolyhedronView& va = pair.va;
      const PolyhedronView& vb = pair.vb;
      const CommonPlane on = find_common_plane(va, vb, with, &pair.warm);
      const CommonPlane off = find_common_plane(va, vb, without, &pair.warm);
      EXPECT_TRUE(same_plane(on, off, true))
          << "seed " << seed << " at " << origin << " m: gap " << on.gap << " vs " << off.gap;
      if (boxes && on.gap < 0.0) ++boxes_overlapping;
      if (!on.certified || off.certified) continue;  // not settled by the parallelepiped certificate
      ++fired;
      if (!boxes) ++fired_ps2;
      if (on.feature == CommonPlaneFeature::kEdgeEdge) ++fired_edge_edge;
      const BruteForce bf = brute_force(va, vb, 0);
      EXPECT_LE(bf.gap, on.gap + 1e-12 * scale) << "certified but not the best plane, seed " << seed;
    }
    std::printf(
        "parallelepiped certificate at %g m: %d of %d overlapping box pairs settled without a round "
        "(%d edge-edge)\n",
        origin, fired, boxes_overlapping, fired_edge_edge);
    EXPECT_EQ(fired_ps2, 0);
    if (origin < 1.0) {  // at the origin and at a hopper bed's coordinates
      EXPECT_GT(fired, boxes_overlapping / 2);
      EXPECT_GT(fired_edge_edge, 0);
    } else {
      EXPECT_EQ(fired, 0);
    }
  }
}

// Pairs of one shape (pick(rng)) in the configurations of a resting bed, where a certificate's uncertain
// cases are: the two bodies turned against each other by 1e-2 to 1e-9 rad (edges nearly parallel, faces
// nearly flush), pressed together along one of A's face normals with an offset across it, overlaps up to
// 5 % of the radii, and warm starts one small step old. The planes with `with` and `without` must be bit
// for bit equal; where only `with` settles the pair by a certificate, the plane must be the brute force's
// optimum. Returns how many overlapping pairs there were and how many of them `with` alone settled.
struct AlignedCounts {
  int overlapping = 0, fired = 0;
};
template <class Pick>
AlignedCounts check_nearly_aligned(int count, std::uint64_t first_seed, Pick pick,
                                   const CommonPlaneSettings& with, const CommonPlaneSettings& without) {
  AlignedCounts n;
  for (int k = 0; k < count; ++k) {
    const std::uint64_t seed = first_seed + k;
    SplitMix64 rng(seed);
    const PolyhedronShape a = pick(rng);
    const PolyhedronShape& b = a;
    const double scale = a.bounding_radius() + b.bounding_radius();
    const double tilt = std::pow(10.0, -rng.uniform(2.0, 9.0));
    Mat3 ra = random_rotation(rng);
    Mat3 rb = ra * Eigen::AngleAxisd(tilt, random_unit(rng)).toRotationMatrix();
    const Vec3 pa = Vec3(0.1, -0.05, 0.3) + 0.01 * gaussian3(rng);
    const Vec3 axis = ra * a.faces()[static_cast<int>(rng.uniform() * a.face_count())].normal;
    const Vec3 across = axis.cross(random_unit(rng)).normalized();
    std::vector<Vec3> sa, sb;
    const PolyhedronView va0 = make_polyhedron_view(a, pa, ra, sa);
    Vec3 pb = pa + rng.uniform(0.0, 0.6) * a.bounding_radius() * across;
    PolyhedronView vb0 = make_polyhedron_view(b, pb, rb, sb);
    pb += (-common_plane_gap(va0, vb0, axis)) * axis;
    const double overlap = rng.uniform(0.0, 0.05) * scale;
    const CommonPlaneWarmStart warm = press_to_overlap(va0, b, rb, overlap, with, pb, sb);
    rb = Eigen::AngleAxisd(std::pow(10.0, -rng.uniform(4.0, 8.0)), random_unit(rng)).toRotationMatrix() * rb;
    pb += 1e-6 * random_unit(rng);
    const PolyhedronView va = make_polyhedron_view(a, pa, ra, sa);
    const PolyhedronView vb = make_polyhedron_view(b, pb, rb, sb);
    const CommonPlane on = find_common_plane(va, vb, with, &warm);
    const CommonPlane off = find_common_plane(va, vb, without, &warm);
    EXPECT_TRUE(same_plane(on, off, true))
        << "seed " << seed << ", tilt " << tilt << ": gap " << on.gap << " vs " << off.gap;
    if (on.gap < 0.0) ++n.overlapping;
    if (!on.certified || off.certified) continue;  // not settled by the certificate that differs
    ++n.fired;
    const BruteForce bf = brute_force(va, vb, 0);
    EXPECT_LE(bf.gap, on.gap + 1e-12 * scale) << "certified but not the best plane, seed " << seed;
  }
  return n;
}

// The parallelepiped certificate on nearly aligned boxes and sheared boxes.
TEST_F(CommonPlaneRandom, ParallelepipedCertificateOnNearlyAlignedBoxes) {
  const int count = 400;
  CommonPlaneSettings with, without;
  without.fcp_parallelepiped_certificate = false;
  // The swept ball's is off in both; the ball's may fire in both.
  with.fcp_swept_ball_certificate = without.fcp_swept_ball_certificate = false;
  const PolyhedronShape& cube = (*paper_)[2];
  const AlignedCounts n = check_nearly_aligned(
      count, 12000, [&](SplitMix64& rng) { return rng.uniform() < 0.5 ? cube : random_affine(cube, rng); },
      with, without);
  std::printf("parallelepiped certificate, nearly aligned boxes: %d of %d overlapping pairs settled by it\n",
              n.fired, n.overlapping);
  EXPECT_GT(n.overlapping, count / 2);
}

// The swept-ball certificate, like the other two, may only skip a round that would have settled: on and
// off, every field of the plane bit for bit the same (rounds included), for random hulls, affine images
// of the paper shapes and PS1 and PS2 themselves at resting overlaps one small step after the previous
// plane. Where it fires the plane must be the brute force's optimum. It must settle most of the
// overlapping pairs whose warm start is an edge-edge plane (those the ball certificate cannot), at the
// origin and 0.52 m from it; 5.2 m away, where its rounding budget nears the slack, only the answer is
// checked; and it must never fire 1 km from the origin, where the rounding of the coordinates
// exceeds the half tie tolerance it has to stay within.
TEST_F(CommonPlaneRandom, SweptBallCertificateGivesTheRoundsAnswer) {
  const int count = 500;
  CommonPlaneSettings with, without;
  without.fcp_swept_ball_certificate = false;
  // The other certificates are off in both, so that this one is what differs.
  with.fcp_ball_certificate = without.fcp_ball_certificate = false;
  with.fcp_parallelepiped_certificate = without.fcp_parallelepiped_certificate = false;
  for (const double origin : {0.0, 0.3, 3.0, 1000.0}) {
    int fired = 0, edge_edge_overlapping = 0;
    for (int k = 0; k < count; ++k) {
      const std::uint64_t seed = 15000 + k;
      SplitMix64 rng(seed);
      auto pick = [&]() {
        return rng.uniform() < 0.3 ? (*paper_)[rng.uniform() < 0.5 ? 0 : 1] : random_shape(rng, *paper_);
      };
      const PolyhedronShape a = pick(), b = pick();
      const double scale = a.bounding_radius() + b.bounding_radius();
      WarmPair pair;
      make_warm_pair(rng, a, b, Vec3::Constant(origin), with, pair);
      const CommonPlane on = find_common_plane(pair.va, pair.vb, with, &pair.warm);
      const CommonPlane off = find_common_plane(pair.va, pair.vb, without, &pair.warm);
      EXPECT_FALSE(off.certified);
      EXPECT_TRUE(same_plane(on, off, true))
          << "seed " << seed << " at " << origin << " m: gap " << on.gap << " vs " << off.gap;
      if (pair.warm.feature == CommonPlaneFeature::kEdgeEdge && on.gap < 0.0) ++edge_edge_overlapping;
      if (!on.certified) continue;
      ++fired;
      const BruteForce bf = brute_force(pair.va, pair.vb, 0);
      EXPECT_LE(bf.gap, on.gap + 1e-12 * scale) << "certified but not the best plane, seed " << seed;
    }
    std::printf(
        "swept-ball certificate at %g m: %d of %d warm pairs settled without a round (%d overlapping "
        "edge-edge warm starts)\n",
        origin, fired, count, edge_edge_overlapping);
    if (origin < 1.0) {
      EXPECT_GT(edge_edge_overlapping, count / 10);
      EXPECT_GT(fired, edge_edge_overlapping / 2);
    } else if (origin > 100.0) {
      EXPECT_EQ(fired, 0);
    }  // at 5.2 m its budget is near the slack: only the answer is checked
  }
}

// The swept-ball certificate on nearly aligned pairs of PS1, PS2, random hulls and affine images.
TEST_F(CommonPlaneRandom, SweptBallCertificateOnNearlyAlignedBodies) {
  const int count = 400;
  CommonPlaneSettings with, without;
  without.fcp_swept_ball_certificate = false;
  const AlignedCounts n = check_nearly_aligned(
      count, 16000,
      [&](SplitMix64& rng) {
        return rng.uniform() < 0.5 ? (*paper_)[rng.uniform() < 0.5 ? 0 : 1] : random_shape(rng, *paper_);
      },
      with, without);
  std::printf("swept-ball certificate, nearly aligned bodies: %d of %d overlapping pairs settled by it\n",
              n.fired, n.overlapping);
  EXPECT_GT(n.overlapping, count / 2);
  EXPECT_GT(n.fired, 0);
}

// apart_along is common_plane_gap's sign, and its value when apart, bit for bit: random pairs and
// normals from well apart to well overlapping, and the touching case g = 0 exactly (not apart).
TEST_F(CommonPlaneRandom, ApartAlongIsTheGapsSign) {
  int apart = 0, not_apart = 0;
  for (int k = 0; k < 400; ++k) {
    SplitMix64 rng(8000 + k);
    const PolyhedronShape a = random_shape(rng, *paper_), b = random_shape(rng, *paper_);
    const double scale = a.bounding_radius() + b.bounding_radius();
    std::vector<Vec3> sa, sb;
    const PolyhedronView va = make_polyhedron_view(a, Vec3::Zero(), random_rotation(rng), sa);
    const Vec3 towards = random_unit(rng);
    const PolyhedronView vb =
        make_polyhedron_view(b, rng.uniform(0.3, 1.3) * scale * towards, random_rotation(rng), sb);
    const Vec3 n = (towards + 0.7 * random_unit(rng)).normalized();  // roughly from A to B
    const double g = common_plane_gap(va, vb, n);
    double got = -1.0;
    ASSERT_EQ(apart_along(va, vb, n, got), g > 0.0) << "seed " << 8000 + k;
    if (g > 0.0) {
      EXPECT_EQ(got, g);
      ++apart;
    } else {
      EXPECT_EQ(got, -1.0);  // left as it was
      ++not_apart;
    }
  }
  EXPECT_GT(apart, 40);
  EXPECT_GT(not_apart, 40);
  // Exactly touching along z: two unit cubes stacked.
  std::vector<Vec3> sa, sb;
  const PolyhedronShape& cube = (*paper_)[2];
  const double h = 2.0 * cube.vertices()[0].cwiseAbs().z();
  const PolyhedronView va = make_polyhedron_view(cube, Vec3::Zero(), Mat3::Identity(), sa);
  const PolyhedronView vb = make_polyhedron_view(cube, Vec3(0.0, 0.0, h), Mat3::Identity(), sb);
  double got = 0.0;
  EXPECT_EQ(common_plane_gap(va, vb, Vec3::UnitZ()), 0.0);
  EXPECT_FALSE(apart_along(va, vb, Vec3::UnitZ(), got));
}

// --- Deterministic and degenerate configurations -------------------------------------------------------

class CommonPlaneFixed : public ::testing::Test {
 protected:
  double half() const { return cube_.vertices()[0].cwiseAbs().x(); }  // half the edge, m
  PolyhedronView view(const Vec3& p, const Mat3& r, std::vector<Vec3>& scratch) const {
    return make_polyhedron_view(cube_, p, r, scratch);
  }
  static CommonPlaneSettings cundall() {
    CommonPlaneSettings s;
    s.method = CommonPlaneMethod::kCundall;
    return s;
  }
  PolyhedronShape cube_ = PolyhedronShape::read(kMeshes + "cube.obj");
  std::vector<Vec3> sa_, sb_;
};

// Rotation taking the cube's (1, 1, 1) corner to +z (and so (-1, -1, -1) to -z).
Mat3 corner_up() {
  return Quat::FromTwoVectors(Vec3(1, 1, 1).normalized(), Vec3::UnitZ()).toRotationMatrix();
}

void expect_sane(const CommonPlane& cp, const PolyhedronView& a, const PolyhedronView& b) {
  EXPECT_TRUE(cp.normal.allFinite());
  EXPECT_TRUE(std::isfinite(cp.gap));
  EXPECT_TRUE(cp.point.allFinite());
  EXPECT_NEAR(cp.normal.norm(), 1.0, 1e-14);
  const double scale = a.shape->bounding_radius() + b.shape->bounding_radius();
  EXPECT_NEAR(cp.gap, common_plane_gap(a, b, cp.normal), 1e-15 * scale);
  // The plane sits midway: A's extreme is gap/2 below it, B's gap/2 above.
  double max_a = -1e300, min_b = 1e300;
  for (const Vec3& x : a.vertices) max_a = std::max(max_a, cp.normal.dot(x) - cp.offset());
  for (const Vec3& y : b.vertices) min_b = std::min(min_b, cp.normal.dot(y) - cp.offset());
  EXPECT_NEAR(max_a, -0.5 * cp.gap, 1e-15 * scale);
  EXPECT_NEAR(min_b, 0.5 * cp.gap, 1e-15 * scale);
}

TEST_F(CommonPlaneFixed, ParallelFacesAlignedCubes) {
  // Face to face, edges parallel, vertices opposite each other: every candidate type ties.
  const double a = half();
  for (double gap : {1e-3 * a, 0.0, -1e-3 * a, -0.2 * a}) {
    const PolyhedronView va = view(Vec3::Zero(), Mat3::Identity(), sa_);
    const PolyhedronView vb = view(Vec3(2 * a + gap, 0, 0), Mat3::Identity(), sb_);
    for (const CommonPlaneSettings& s : {CommonPlaneSettings{}, cundall()}) {
      const CommonPlane cp = find_common_plane(va, vb, s);
      expect_sane(cp, va, vb);
      EXPECT_NEAR(cp.gap, gap, 1e-15 * a) << "gap " << gap;
      EXPECT_NEAR(cp.normal.x(), 1.0, 1e-15) << "gap " << gap;
      EXPECT_NEAR(cp.point.x(), a + 0.5 * gap, 1e-15 * a) << "gap " << gap;
    }
  }
}

TEST_F(CommonPlaneFixed, CoincidentBodies) {
  // Same place, same orientation: the centroid line has no direction; the overlap is a full edge.
  const PolyhedronView va = view(Vec3::Zero(), Mat3::Identity(), sa_);
  const PolyhedronView vb = view(Vec3::Zero(), Mat3::Identity(), sb_);
  for (const CommonPlaneSettings& s : {CommonPlaneSettings{}, cundall()}) {
    const CommonPlane cp = find_common_plane(va, vb, s);
    expect_sane(cp, va, vb);
    EXPECT_NEAR(cp.gap, -2 * half(), 1e-15 * half());
  }
}

TEST_F(CommonPlaneFixed, CoincidentCornersTouching) {
  // Corner on corner, exactly touching: p = q, so the bisector of pq has no direction.
  const double r = cube_.bounding_radius();
  const PolyhedronView va = view(Vec3::Zero(), corner_up(), sa_);
  const Mat3 twist = Eigen::AngleAxisd(0.3, Vec3::UnitZ()).toRotationMatrix();
  const PolyhedronView vb = view(Vec3(0, 0, 2 * r), twist * corner_up(), sb_);
  ASSERT_NEAR((va.vertices[7] - vb.vertices[0]).norm(), 0.0, 1e-17);
  for (const CommonPlaneSettings& s : {CommonPlaneSettings{}, cundall()}) {
    const CommonPlane cp = find_common_plane(va, vb, s);
    expect_sane(cp, va, vb);
    EXPECT_NEAR(cp.gap, 0.0, 1e-15 * r);
    EXPECT_NEAR(cp.point.z(), r, 1e-15 * r);
  }
}

TEST_F(CommonPlaneFixed, CrossedEdgesTouching) {
  // A's top edge along x, B's bottom edge along y, just touching at the origin: the optimum is e_A x e_B.
  const double a = half();
  const Mat3 ra = Eigen::AngleAxisd(kPi / 4, Vec3::UnitX()).toRotationMatrix();
  const Mat3 rb = Eigen::AngleAxisd(kPi / 4, Vec3::UnitY()).toRotationMatrix();
  const double d = a * std::sqrt(2.0);  // centre to edge
  for (double gap : {0.0, 1e-4 * a, -1e-3 * a}) {
    const PolyhedronView va = view(Vec3(0, 0, -d), ra, sa_);
    const PolyhedronView vb = view(Vec3(0, 0, d + gap), rb, sb_);
    for (const CommonPlaneSettings& s : {CommonPlaneSettings{}, cundall()}) {
      const CommonPlane cp = find_common_plane(va, vb, s);
      expect_sane(cp, va, vb);
      EXPECT_NEAR(cp.gap, gap, 1e-15 * a);
      EXPECT_NEAR(cp.normal.z(), 1.0, 1e-15);
    }
  }
}

TEST_F(CommonPlaneFixed, CundallConvergesWhereTheOptimumIsSmooth) {
  // Corner facing corner with a lateral offset: the only active pair near the optimum is the two corners,
  // so g(n) = |q - p| cos(angle to q - p) is smooth there and the compass search must end within its
  // angular resolution: error <= |q - p| (1 - cos k_min) < |q - p| k_min^2 (stated tolerance).
  const double r = cube_.bounding_radius();
  const PolyhedronView va = view(Vec3::Zero(), corner_up(), sa_);
  const Mat3 twist = Eigen::AngleAxisd(0.7, Vec3::UnitZ()).toRotationMatrix();
  const PolyhedronView vb = view(Vec3(0.1 * r, 0.05 * r, 2.2 * r), twist * corner_up(), sb_);
  const double dist = (vb.vertices[0] - va.vertices[7]).norm();
  const BruteForce bf = brute_force(va, vb);
  ASSERT_NEAR(bf.gap, dist, 1e-15 * r);  // the construction really is corner-corner
  const CommonPlaneSettings s = cundall();
  const CommonPlane cp = find_common_plane(va, vb, s);
  const double k_min = std::tan(s.cundall_min_angle);
  EXPECT_LE(dist - cp.gap, dist * k_min * k_min);
  EXPECT_GE(dist - cp.gap, -1e-15 * r);
  std::printf("Cundall corner-corner: error %.2e of the gap after %d rounds\n", (dist - cp.gap) / dist,
              cp.iterations);
  // FCP takes the bisector of the closest corners: exact.
  const CommonPlane f = find_common_plane(va, vb, CommonPlaneSettings{});
  EXPECT_NEAR(f.gap, dist, 1e-15 * r);
}

TEST_F(CommonPlaneFixed, WarmStartAtTheAnswerTakesOneRound) {
  const double a = half();
  const Mat3 ra = Eigen::AngleAxisd(0.2, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  const PolyhedronView va = view(Vec3::Zero(), ra, sa_);
  const PolyhedronView vb = view(Vec3(2.5 * a, 0.3 * a, 0.1 * a), Mat3::Identity(), sb_);
  const CommonPlane cold = find_common_plane(va, vb, CommonPlaneSettings{});
  const CommonPlaneWarmStart warm{cold.normal, cold.gap};
  const CommonPlane hot = find_common_plane(va, vb, CommonPlaneSettings{}, &warm);
  EXPECT_EQ(hot.iterations, 1);
  EXPECT_EQ(hot.gap, cold.gap);
  EXPECT_GT(cold.iterations, 1);
}

TEST_F(CommonPlaneFixed, SeparationGrowsUntilReallyApart) {
  const double a = half();
  const Mat3 ra = Eigen::AngleAxisd(0.4, Vec3(1, -2, 1).normalized()).toRotationMatrix();
  const PolyhedronView va = view(Vec3::Zero(), ra, sa_);
  const PolyhedronView vb = view(Vec3(1.9 * a, 0.2 * a, 0), Mat3::Identity(), sb_);
  const Vec3 n0 = Vec3(1, 0.1, 0).normalized();
  const double g0 = common_plane_gap(va, vb, n0);
  ASSERT_LT(g0, 0.0);
  CommonPlaneSettings s;
  // Nezami's tran = a previous gap that is too small: the kappa loop must take over.
  const double small = 1e-3 * -g0;
  const Separation sep = separate_along(va, vb, n0, small, s);
  EXPECT_GT(sep.rounds, 1);
  EXPECT_NEAR(sep.translation, small * std::pow(s.separation_growth, sep.rounds - 1),
              1e-12 * sep.translation);
  // Really separated: with B moved by tran n0, every vertex of A is below and every vertex of B above the
  // midway plane of normal n0.
  double max_a = -1e300, min_b = 1e300;
  for (const Vec3& x : va.vertices) max_a = std::max(max_a, n0.dot(x));
  for (const Vec3& y : vb.vertices) min_b = std::min(min_b, n0.dot(y + sep.translation * n0));
  const double mid = 0.5 * (max_a + min_b);
  for (const Vec3& x : va.vertices) EXPECT_LT(n0.dot(x), mid);
  for (const Vec3& y : vb.vertices) EXPECT_GT(n0.dot(y + sep.translation * n0), mid);
  // Just enough: one growth step less would not have separated them.
  EXPECT_LE(g0 + sep.translation / s.separation_growth, 0.0);
  // A larger kappa takes fewer rounds.
  s.separation_growth = 4.0;
  EXPECT_LT(separate_along(va, vb, n0, small, s).rounds, sep.rounds);
  // Already separated along n0: nothing to do.
  const PolyhedronView far = view(Vec3(3 * a, 0, 0), Mat3::Identity(), sb_);
  EXPECT_EQ(separate_along(va, far, Vec3::UnitX(), small, s).rounds, 0);
}

// A prism on a 70-gon: face on face, a whole end face is tied, more than FCP's lists hold (64 tied
// vertices, 32 edges or faces at a time), so the fallbacks (testing every vertex, edges in chunks) run.
TEST(CommonPlaneLargeFaces, PrismsFaceOnFaceMatchTheBruteForce) {
  const int sides = 70;
  const double radius = 0.01, height = 0.004;
  std::vector<Vec3> v;
  for (double z : {-0.5 * height, 0.5 * height})
    for (int k = 0; k < sides; ++k) {
      const double t = 2.0 * kPi * k / sides;
      v.emplace_back(radius * std::cos(t), radius * std::sin(t), z);
    }
  Tris t;
  for (int k = 1; k + 1 < sides; ++k) {
    t.push_back({0, k + 1, k});                      // bottom, seen from below
    t.push_back({sides, sides + k, sides + k + 1});  // top
  }
  for (int k = 0; k < sides; ++k) {
    const int k1 = (k + 1) % sides;
    t.push_back({k, k1, sides + k1});
    t.push_back({k, sides + k1, sides + k});
  }
  const PolyhedronShape prism = PolyhedronShape::from_triangles(v, t, "70-gon prism");
  ASSERT_EQ(prism.face_count(), sides + 2);
  const double scale = 2.0 * prism.bounding_radius();
  std::vector<Vec3> sa, sb;
  for (double overlap : {1e-4 * height, 0.0, -1e-4 * height}) {
    for (double twist : {0.0, 0.01}) {
      const PolyhedronView va = make_polyhedron_view(prism, Vec3::Zero(), Mat3::Identity(), sa);
      const Mat3 rb = Eigen::AngleAxisd(twist, Vec3::UnitZ()).toRotationMatrix();
      const PolyhedronView vb =
          make_polyhedron_view(prism, Vec3(0.2 * radius, 0.0, height - overlap), rb, sb);
      const BruteForce bf = brute_force(va, vb, 0);
      const CommonPlane cold = find_common_plane(va, vb, CommonPlaneSettings{});
      EXPECT_NEAR(cold.gap, bf.gap, kFcpTolerance * scale) << overlap << " " << twist;
      EXPECT_NEAR(cold.gap, -overlap, 1e-15 * scale);
      const CommonPlaneWarmStart ws = warm_start(cold);
      const CommonPlane hot = find_common_plane(va, vb, CommonPlaneSettings{}, &ws);
      EXPECT_NEAR(hot.gap, bf.gap, kFcpTolerance * scale) << overlap << " " << twist;
    }
  }
}

TEST_F(CommonPlaneFixed, ViewReusesScratch) {
  std::vector<Vec3> scratch(cube_.vertex_count());
  const Vec3* data = scratch.data();
  const PolyhedronView v = view(Vec3(1, 2, 3), corner_up(), scratch);
  EXPECT_EQ(scratch.data(), data);
  EXPECT_EQ(v.vertices.data(), data);
  EXPECT_TRUE(v.vertices[3].isApprox(Vec3(1, 2, 3) + corner_up() * cube_.vertices()[3], 1e-15));
}

}  // namespace
}  // namespace polydem
