#include "polydem/cluster_shape.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <istream>
#include <limits>
#include <map>
#include <queue>
#include <sstream>
#include <tuple>

#include "polydem/error.hpp"

namespace polydem {

namespace {

// ---------------------------------------------------------------------------------------------------------
// .clu reading and writing

// A sub-sphere may exceed the stated bounding radius by this fraction of it: the generator writes ten
// significant digits, so |c| + r recomputed from the file can exceed the exact value by a few 1e-10 R.
constexpr double kBoundingRadiusSlack = 1e-9;

[[noreturn]] void fail(const std::string& label, int line, const std::string& reason) {
  throw InputError(input_location(label, line, "") + ": " + reason);
}

// from_chars is locale-independent, unlike strtod; it rejects a leading '+', which we allow.
double parse_number(const std::string& token, const std::string& what, const std::string& label, int line) {
  const char* first = token.data();
  const char* last = first + token.size();
  if (first != last && *first == '+') ++first;
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(first, last, value);
  if (ec == std::errc::result_out_of_range) fail(label, line, what + " '" + token + "' is out of range");
  if (ec != std::errc() || ptr != last || first == last)
    fail(label, line, "cannot read " + what + " from '" + token + "'");
  if (!std::isfinite(value)) fail(label, line, what + " is not finite ('" + token + "')");
  return value;
}

std::string format_double(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.9e", v);
  return buffer;
}

std::string format_fixed(double v, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, v);
  return buffer;
}

std::string format_general(double v, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*g", digits, v);
  return buffer;
}

void check_spheres(const std::vector<SubSphere>& spheres, const std::string& label) {
  if (spheres.empty()) throw InputError(label + ": a cluster needs at least one sub-sphere");
  for (std::size_t i = 0; i < spheres.size(); ++i) {
    const SubSphere& s = spheres[i];
    if (!s.centre.allFinite() || !std::isfinite(s.radius) || !(s.radius > 0.0))
      throw InputError(label + ": sub-sphere " + std::to_string(i) +
                       " needs a finite centre and a positive, finite radius");
  }
}

// ---------------------------------------------------------------------------------------------------------
// Union of spheres: adaptive octree with exact box-sphere classification (bounds in the header).

// P(U1 + U2 + U3 <= t) for independent U_k uniform on [-w_k, w_k], i.e. the fraction of a box with half
// sides w_k below a plane at signed distance t from its centre. The corner formula divides by w1 w2 w3, so
// widths below kThinWidth * w1 are dropped and their sum s moves t instead: the true value then lies
// between F(t - s) and F(t + s), and `upper` selects which bound is returned.
constexpr double kThinWidth = 1e-3;

double uniform_sum_cdf(std::array<double, 3> w, double t, bool upper) {
  std::sort(w.begin(), w.end(), [](double a, double b) { return a > b; });
  int n = 3;
  double shift = 0.0;
  while (n > 1 && w[n - 1] < kThinWidth * w[0]) shift += w[--n];
  const double s = (upper ? t + shift : t - shift) + w[0] + w[1] * (n > 1) + w[2] * (n > 2);
  double sum = 0.0, scale = 1.0;
  for (int k = 0; k < n; ++k) scale *= 2.0 * w[k] * (k + 1);  // n! prod(2 w_k)
  for (int subset = 0; subset < (1 << n); ++subset) {
    double corner = s;
    int bits = 0;
    for (int k = 0; k < n; ++k)
      if (subset & (1 << k)) {
        corner -= 2.0 * w[k];
        ++bits;
      }
    if (corner > 0.0) sum += ((bits % 2) ? -1.0 : 1.0) * std::pow(corner, n);
  }
  return std::clamp(sum / scale, 0.0, 1.0);
}

// What the estimate may get wrong on one boundary leaf: |nu(L)| <= net and |nu|(L) <= total, where nu is
// the estimated minus the true measure on the leaf.
struct LeafError {
  double net = 0.0;    // m^3
  double total = 0.0;  // m^3
};

struct OctreeSums {
  double inside_volume = 0.0;  // boxes inside one sphere
  double leaf_volume = 0.0;    // estimated union volume in boundary leaves
  Vec3 first = Vec3::Zero();   // estimated integral of x (relative to the root centre)
  Mat3 second = Mat3::Zero();  // estimated integral of x x^T
  // Over boundary leaves with centre p and half diagonal rho: sums of net, net |p|, net |p|^2, and of
  // rho total, rho total |p|, rho^2 total. They give the centroid and tensor bounds (octree_union).
  double e0 = 0.0, e1 = 0.0, e2 = 0.0, t0 = 0.0, t1 = 0.0, t2 = 0.0;
  long long boundary_leaves = 0;
};

class UnionOctree {
 public:
  UnionOctree(const std::vector<SubSphere>& spheres, const Vec3& origin, int max_depth)
      : max_depth_(max_depth), lists_(static_cast<std::size_t>(max_depth) + 2) {
    for (const SubSphere& s : spheres) {
      centres_.push_back(s.centre - origin);
      radii_.push_back(s.radius);
    }
    for (auto& list : lists_) list.reserve(spheres.size());
    for (std::size_t i = 0; i < spheres.size(); ++i) lists_[0].push_back(static_cast<int>(i));
  }

  OctreeSums run(double half) {
    visit(Vec3::Zero(), half, 0);
    return sums_;
  }

 private:
  void add_box(const Vec3& p, double half, double fraction) {
    const double h = 2.0 * half;
    const double v = fraction * h * h * h;
    sums_.first += v * p;
    sums_.second += v * (p * p.transpose() + Mat3::Identity() * (h * h / 12.0));
  }

  // A leaf crossed by the surface of sphere i alone holds exactly ball_i ∩ box. With u the unit vector
  // from the sphere centre c to the box centre p, the ball lies below the plane u.(x - c) = r, and a box
  // point below u.(x - c) = sqrt(r^2 - w^2) is in the ball when w bounds its distance from the axis
  // through c along u (and it is not farther behind c than that). So the leaf volume is bracketed by two
  // plane cuts of the box; the gap is the curvature sagitta, ~h^2 / (2 r) per unit area, which makes these
  // leaves a second-order error instead of the first-order h^3 / 2 of a leaf counted at one half.
  // Returns false when the bracket does not apply (box not small against the sphere).
  bool bracket(const Vec3& p, double half, int i, double* fraction, LeafError* error) const {
    const Vec3 axis = p - centres_[i];
    const double distance = axis.norm();
    const double r = radii_[i];
    if (!(distance > 0.0)) return false;
    const Vec3 u = axis / distance;
    const Vec3 au = u.cwiseAbs();
    // Corners project onto u at half * (+-u_x +-u_y +-u_z); the smallest |projection| gives the largest
    // distance from the axis: w^2 = 3 half^2 - (half * min |+-u_x +-u_y +-u_z|)^2.
    const double min_projection =
        std::min({au.sum(), std::abs(au.x() + au.y() - au.z()), std::abs(au.x() - au.y() + au.z()),
                  std::abs(au.x() - au.y() - au.z())});
    const double w2 = half * half * (3.0 - min_projection * min_projection);
    if (!(w2 < r * r)) return false;
    const double inner = std::sqrt(r * r - w2);
    const double reach = half * au.sum();  // largest |u.(x - p)| over the box
    if (distance - reach < -inner) return false;
    const std::array<double, 3> widths = {half * au.x(), half * au.y(), half * au.z()};
    const double lo = uniform_sum_cdf(widths, inner - distance, false);
    const double hi = uniform_sum_cdf(widths, r - distance, true);
    // The estimate cuts at the mean sagitta instead of the bracket's midpoint: over the box the squared
    // distance from the axis averages 2 half^2 / 3, and the sphere lies r - rho^2 / (2 r) along u at
    // distance rho from the axis. The midpoint would be biased low by about half the bracket.
    const double sagitta = half * half / (3.0 * r);
    *fraction = std::clamp(uniform_sum_cdf(widths, r - sagitta - distance, false), lo, hi);
    const double h = 2.0 * half;
    const double v = h * h * h;
    error->net = std::max(hi - *fraction, *fraction - lo) * v;
    // |nu|(L) = (1 - f)|K| + f (v - |K|) with f the estimated fraction, linear in |K| in [lo v, hi v].
    const double f = *fraction;
    error->total = std::max((1.0 - 2.0 * f) * lo + f, (1.0 - 2.0 * f) * hi + f) * v;
    return true;
  }

  void visit(const Vec3& p, double half, int depth) {
    const std::vector<int>& candidates = lists_[depth];
    std::vector<int>& kept = lists_[depth + 1];
    kept.clear();
    for (int i : candidates) {
      const Eigen::Array3d d = (p - centres_[i]).cwiseAbs().array();
      const double nearest2 = (d - half).max(0.0).square().sum();
      const double farthest2 = (d + half).square().sum();
      const double r2 = radii_[i] * radii_[i];
      if (farthest2 <= r2) {
        const double h = 2.0 * half;
        sums_.inside_volume += h * h * h;
        add_box(p, half, 1.0);
        return;
      }
      if (nearest2 < r2) kept.push_back(i);
    }
    if (kept.empty()) return;
    if (depth < max_depth_) {
      const double q = 0.5 * half;
      for (int c = 0; c < 8; ++c) {
        const Vec3 child = p + Vec3((c & 1) ? q : -q, (c & 2) ? q : -q, (c & 4) ? q : -q);
        visit(child, q, depth + 1);
      }
      return;
    }
    // A leaf that more than one surface crosses (near the creases of the union) is counted at one half,
    // which is wrong by at most half its volume, pointwise by at most 1/2.
    const double h = 2.0 * half;
    const double v = h * h * h;
    double fraction = 0.5;
    LeafError error{0.5 * v, 0.5 * v};
    if (kept.size() == 1 && !bracket(p, half, kept[0], &fraction, &error)) {
      fraction = 0.5;
      error = {0.5 * v, 0.5 * v};
    }
    const double rho = std::sqrt(3.0) * half;
    const double pn = p.norm();
    sums_.leaf_volume += fraction * v;
    sums_.e0 += error.net;
    sums_.e1 += error.net * pn;
    sums_.e2 += error.net * pn * pn;
    sums_.t0 += rho * error.total;
    sums_.t1 += rho * error.total * pn;
    sums_.t2 += rho * rho * error.total;
    ++sums_.boundary_leaves;
    add_box(p, half, fraction);
  }

  int max_depth_;
  std::vector<Vec3> centres_;
  std::vector<double> radii_;
  std::vector<std::vector<int>> lists_;  // candidate spheres per depth, reused along the DFS path
  OctreeSums sums_;
};

// Leaves beyond this make the integration slower than a template load should be (tens of seconds).
constexpr double kMaxBoundaryLeaves = 2e8;
constexpr int kStartDepth = 5;
constexpr int kMaxDepth = 20;

UnionMassProperties octree_union(const std::vector<SubSphere>& spheres, double tolerance,
                                 const std::string& label) {
  Vec3 lo = spheres[0].centre.array() - spheres[0].radius;
  Vec3 hi = spheres[0].centre.array() + spheres[0].radius;
  for (const SubSphere& s : spheres) {
    lo = lo.cwiseMin((s.centre.array() - s.radius).matrix());
    hi = hi.cwiseMax((s.centre.array() + s.radius).matrix());
  }
  const Vec3 origin = 0.5 * (lo + hi);
  const double half = 0.5 * (hi - lo).maxCoeff();

  // Deepen one level at a time: each level costs about four times the previous one, so the shallower
  // attempts add at most a third to the cost of the last.
  int depth = kStartDepth;
  OctreeSums sums;
  for (;; ++depth) {
    sums = UnionOctree(spheres, origin, depth).run(half);
    if (sums.inside_volume > 0.0 && sums.e0 <= tolerance * sums.inside_volume) break;
    if (depth + 1 > kMaxDepth || 4.0 * static_cast<double>(sums.boundary_leaves) > kMaxBoundaryLeaves)
      throw InputError(label + ": the union volume cannot be integrated to a relative error of " +
                       format_general(tolerance, 3) + " within " + format_general(kMaxBoundaryLeaves, 2) +
                       " octree leaves; use a larger tolerance");
  }

  UnionMassProperties out;
  out.volume = sums.inside_volume + sums.leaf_volume;
  const Vec3 g = sums.first / out.volume;  // relative to the root centre
  const Mat3 about_origin = Mat3::Identity() * sums.second.trace() - sums.second;
  out.second_moment = about_origin - out.volume * (Mat3::Identity() * g.squaredNorm() - g * g.transpose());
  out.centroid = origin + g;

  // On a leaf L with centre p, |x - g_est| <= |p| + |g| + rho, so with y = p - g_est:
  //   |integral of (x - g_est) dnu|      <= sum |y| net + rho total                       = i1
  //   ||integral of S(x - g_est) dnu||_2 <= sum |y|^2 net + 2 rho (2|y| + rho) total      = i2
  // because ||S(y + e) - S(y)||_2 <= 2 |e| (2|y| + |e|). |y| <= |p| + |g| turns them into the sums.
  const double gn = g.norm();
  const double i1 = sums.e1 + gn * sums.e0 + sums.t0;
  const double i2 =
      sums.e2 + 2.0 * gn * sums.e1 + gn * gn * sums.e0 + 4.0 * sums.t1 + 4.0 * gn * sums.t0 + 2.0 * sums.t2;
  out.volume_bound = sums.e0;
  out.centroid_bound = i1 / sums.inside_volume;
  out.second_moment_bound = i2 + i1 * i1 / sums.inside_volume;
  out.octree_depth = depth;
  out.boundary_leaves = sums.boundary_leaves;
  return out;
}

}  // namespace

ClusterFile parse_cluster_file(std::istream& in, const std::string& label) {
  ClusterFile file;
  std::string text;
  int line = 0;
  while (std::getline(in, text)) {
    ++line;
    if (const auto hash = text.find('#'); hash != std::string::npos) text.erase(hash);
    std::istringstream fields(text);
    std::vector<std::string> tokens;
    for (std::string token; fields >> token;) tokens.push_back(token);
    if (tokens.empty()) continue;

    if (tokens[0] == "bounding_radius") {
      if (tokens.size() != 2) fail(label, line, "expected 'bounding_radius R' with one number");
      if (file.bounding_radius > 0.0) fail(label, line, "bounding_radius is given twice");
      if (!file.spheres.empty()) fail(label, line, "bounding_radius must come before the first sub-sphere");
      const double r = parse_number(tokens[1], "bounding_radius", label, line);
      if (!(r > 0.0)) fail(label, line, "bounding_radius must be positive, got " + tokens[1]);
      file.bounding_radius = r;
      continue;
    }
    if (tokens.size() != 4)
      fail(label, line,
           "expected a sub-sphere 'x y z r' (4 numbers) or 'bounding_radius R', found " +
               std::to_string(tokens.size()) + " fields");
    SubSphere s;
    s.centre = Vec3(parse_number(tokens[0], "x", label, line), parse_number(tokens[1], "y", label, line),
                    parse_number(tokens[2], "z", label, line));
    s.radius = parse_number(tokens[3], "radius", label, line);
    if (!(s.radius > 0.0)) fail(label, line, "radius must be positive, got " + tokens[3]);
    const double reach = s.centre.norm() + s.radius;
    if (file.bounding_radius > 0.0 && reach > file.bounding_radius * (1.0 + kBoundingRadiusSlack))
      fail(label, line,
           "sub-sphere reaches " + format_general(reach, 10) + " m from the origin (|centre| + r), beyond " +
               "bounding_radius " + format_general(file.bounding_radius, 10) + " m");
    file.spheres.push_back(s);
  }
  if (file.spheres.empty())
    throw InputError(label + ": no sub-spheres; a cluster needs at least one line 'x y z r'");
  return file;
}

ClusterFile read_cluster_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open cluster file");
  return parse_cluster_file(in, path);
}

std::string format_cluster_file(const ClusterFile& file, const std::vector<std::string>& comment) {
  std::string out;
  for (const std::string& c : comment) out += "# " + c + "\n";
  if (file.bounding_radius > 0.0) out += "bounding_radius " + format_double(file.bounding_radius) + "\n";
  out += "# x y z r (m)\n";
  for (const SubSphere& s : file.spheres) {
    out += format_double(s.centre.x()) + " " + format_double(s.centre.y()) + " " +
           format_double(s.centre.z()) + " " + format_double(s.radius) + "\n";
  }
  return out;
}

UnionMassProperties union_mass_properties(const std::vector<SubSphere>& spheres,
                                          double relative_volume_tolerance, const std::string& label) {
  check_spheres(spheres, label);
  if (!(relative_volume_tolerance > 0.0 && relative_volume_tolerance < 1.0))
    throw InputError(label + ": relative volume tolerance must lie in (0, 1)");
  if (spheres.size() == 1) {
    // Closed form: a solid ball has J = (2/5) r^2 V about its centre on every axis.
    const SubSphere& s = spheres[0];
    UnionMassProperties out;
    out.volume = 4.0 / 3.0 * kPi * s.radius * s.radius * s.radius;
    out.centroid = s.centre;
    out.second_moment = Mat3::Identity() * (0.4 * s.radius * s.radius * out.volume);
    return out;
  }
  return octree_union(spheres, relative_volume_tolerance, label);
}

ClusterShape::ClusterShape(const std::vector<SubSphere>& spheres, std::string label,
                           double relative_volume_tolerance)
    : label_(std::move(label)) {
  properties_ = union_mass_properties(spheres, relative_volume_tolerance, label_);
  const Mat3& j = properties_.second_moment;
  const Eigen::SelfAdjointEigenSolver<Mat3> eigen(j);
  const Vec3 moments = eigen.eigenvalues();  // ascending
  // If the moments agree within what the integration resolves, the principal axes are not determined by
  // the data; keep the input axes so a symmetric template (a sphere, the cube cluster) is not turned
  // arbitrarily. Then the off-diagonal terms are within the stated tensor bound, not exactly zero.
  const double resolved = 2.0 * properties_.second_moment_bound + 1e-12 * moments.maxCoeff();
  if (moments.maxCoeff() - moments.minCoeff() <= resolved) {
    axes_ = Mat3::Identity();
    principal_moments_ = j.diagonal();
  } else {
    // Eigenvectors have no sign; fix it (largest component positive) so the frame is reproducible, and
    // take the third axis as the cross product so the frame is right-handed.
    Mat3 axes = eigen.eigenvectors();
    for (int k = 0; k < 2; ++k) {
      Eigen::Index at = 0;
      axes.col(k).cwiseAbs().maxCoeff(&at);
      if (axes(at, k) < 0.0) axes.col(k) = -axes.col(k);
    }
    axes.col(2) = axes.col(0).cross(axes.col(1));
    axes_ = axes;
    principal_moments_ = moments;
  }
  for (const SubSphere& s : spheres) {
    SubSphere body;
    body.centre = axes_.transpose() * (s.centre - properties_.centroid);
    body.radius = s.radius;
    bounding_radius_ = std::max(bounding_radius_, body.centre.norm() + body.radius);
    spheres_.push_back(body);
  }
}

ClusterShape ClusterShape::load(const std::string& path, double relative_volume_tolerance) {
  return ClusterShape(read_cluster_file(path).spheres, path, relative_volume_tolerance);
}

std::string ClusterShape::summary(double density) const {
  double sum = 0.0;
  for (const SubSphere& s : spheres_) sum += 4.0 / 3.0 * kPi * s.radius * s.radius * s.radius;
  const double v = properties_.volume;
  const Vec3 inertia = principal_inertia(density);
  const double inertia_bound = density * properties_.second_moment_bound;
  const Vec3 com_mm = 1e3 * properties_.centroid;
  return label_ + ": " + std::to_string(spheres_.size()) + " sub-spheres, union volume " +
         format_general(v, 6) + " m^3 (+-" + format_general(100.0 * properties_.volume_bound / v, 2) +
         "%; sum of sub-spheres " + format_fixed(sum / v, 3) + "x), mass " +
         format_general(1e3 * mass(density), 5) + " g at " + format_general(density, 6) +
         " kg/m^3, principal inertia (" + format_general(inertia.x(), 5) + ", " +
         format_general(inertia.y(), 5) + ", " + format_general(inertia.z(), 5) + ") kg m^2 (+-" +
         format_general(inertia_bound, 2) + "), bounding radius " + format_fixed(1e3 * bounding_radius_, 4) +
         " mm about the COM, COM at (" + format_fixed(com_mm.x(), 4) + ", " + format_fixed(com_mm.y(), 4) +
         ", " + format_fixed(com_mm.z(), 4) + ") mm in the file frame";
}

// ---------------------------------------------------------------------------------------------------------
// Generator: greedy maximum coverage with inscribed spheres.
//
// The paper inscribes the sub-spheres into the particle so that each touches the real surface with a
// tangent plane (section 2.2). For a convex polyhedron the largest sphere inside it centred at c has radius
// min over faces of (b_f - n_f . c), i.e. it touches the nearest face plane, and any smaller sphere at c
// covers less; so a candidate is just a centre. The fit maximises the union volume, which for inscribed
// spheres is the same as minimising the volume of the polyhedron left uncovered:
//   1. Samples: centres of a cubic grid of spacing s (grid_cells along the longest side) inside the mesh.
//   2. Candidates: a lattice of spacing candidate_stride * s through the centre of the bounding box, each
//      with its inscribed radius (>= min_radius).
//   3. Repeat N times: take the candidate covering the most uncovered samples (lazy greedy: coverage gains
//      only shrink, so a stale gain is an upper bound and only the top of the queue is re-evaluated), then
//      move its centre by a pattern search (26 lattice directions, steps halved down to s/8) while the gain
//      grows, since the best centre is rarely on the grid; mark its samples covered.
//   Greedy maximum coverage is within (1 - 1/e) of the best N-subset of the candidates (Nemhauser, Wolsey
//   and Fisher 1978). Ties go to the lowest candidate index, so the fit is deterministic without a seed.

namespace {

struct ConvexPlanes {
  std::vector<Vec3> normals;  // unit, outward
  std::vector<double> offsets;
  // Distance from an interior point to the surface; negative outside.
  double depth(const Vec3& x) const {
    double d = std::numeric_limits<double>::infinity();
    for (std::size_t f = 0; f < normals.size(); ++f) d = std::min(d, offsets[f] - normals[f].dot(x));
    return d;
  }
};

ConvexPlanes convex_planes(const std::vector<Vec3>& vertices,
                           const std::vector<std::array<int, 3>>& triangles, const std::string& label,
                           double* volume) {
  if (vertices.size() < 4 || triangles.size() < 4)
    throw InputError(label + ": a closed mesh needs at least 4 vertices and 4 triangles");
  for (const Vec3& v : vertices)
    if (!v.allFinite()) throw InputError(label + ": mesh has a non-finite vertex coordinate");
  double size = 0.0;
  for (const Vec3& v : vertices) size = std::max(size, (v - vertices[0]).norm());

  std::map<std::pair<int, int>, int> directed;
  ConvexPlanes planes;
  double six_volume = 0.0;
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    const auto& tri = triangles[t];
    for (int k = 0; k < 3; ++k) {
      if (tri[k] < 0 || tri[k] >= static_cast<int>(vertices.size()))
        throw InputError(label + ": triangle " + std::to_string(t) + " refers to a missing vertex");
      ++directed[{tri[k], tri[(k + 1) % 3]}];
    }
    const Vec3& a = vertices[tri[0]];
    const Vec3 n = (vertices[tri[1]] - a).cross(vertices[tri[2]] - a);
    if (n.norm() <= 1e-12 * size * size)
      throw InputError(label + ": triangle " + std::to_string(t) + " is degenerate (zero area)");
    planes.normals.push_back(n.normalized());
    planes.offsets.push_back(planes.normals.back().dot(a));
    six_volume += a.dot(vertices[tri[1]].cross(vertices[tri[2]]));
  }
  // Closed and consistently wound: every directed edge once, and its reverse once.
  for (const auto& [edge, count] : directed) {
    const auto reverse = directed.find({edge.second, edge.first});
    if (count != 1 || reverse == directed.end() || reverse->second != 1)
      throw InputError(label + ": mesh is not closed and consistently wound (edge " +
                       std::to_string(edge.first) + "-" + std::to_string(edge.second) + ")");
  }
  if (!(six_volume > 0.0)) throw InputError(label + ": mesh is wound inward (negative volume)");
  const double tolerance = 1e-9 * size;
  for (std::size_t f = 0; f < planes.normals.size(); ++f) {
    for (std::size_t v = 0; v < vertices.size(); ++v) {
      const double out = planes.normals[f].dot(vertices[v]) - planes.offsets[f];
      if (out > tolerance)
        throw InputError(label + ": mesh is not convex: vertex " + std::to_string(v) + " lies " +
                         format_general(out, 3) + " m outside the plane of triangle " + std::to_string(f));
    }
  }
  *volume = six_volume / 6.0;
  return planes;
}

// The sample grid with an "uncovered" flag per sample, grouped in bricks so that coverage queries skip
// bricks with nothing left to cover (after the first large sphere, most of the interior).
class CoverageGrid {
 public:
  static constexpr int kBrick = 8;

  CoverageGrid(const ConvexPlanes& planes, const Vec3& lo, const Vec3& hi, int cells) {
    spacing_ = (hi - lo).maxCoeff() / cells;
    for (int a = 0; a < 3; ++a) {
      n_[a] = std::max(1, static_cast<int>(std::ceil((hi[a] - lo[a]) / spacing_ - 1e-9)));
      // Centre the grid on the box so a symmetric mesh gets a symmetric grid.
      origin_[a] = 0.5 * (lo[a] + hi[a]) - 0.5 * n_[a] * spacing_;
      bricks_[a] = (n_[a] + kBrick - 1) / kBrick;
    }
    uncovered_.assign(static_cast<std::size_t>(n_[0]) * n_[1] * n_[2], 0);
    brick_count_.assign(static_cast<std::size_t>(bricks_[0]) * bricks_[1] * bricks_[2], 0);
    for (int k = 0; k < n_[2]; ++k)
      for (int j = 0; j < n_[1]; ++j)
        for (int i = 0; i < n_[0]; ++i) {
          if (planes.depth(point(i, j, k)) > 0.0) {
            uncovered_[index(i, j, k)] = 1;
            ++brick_count_[brick(i, j, k)];
            ++inside_;
          }
        }
  }

  double spacing() const { return spacing_; }
  int cells(int axis) const { return n_[axis]; }
  long long inside() const { return inside_; }
  Vec3 point(int i, int j, int k) const { return origin_ + spacing_ * Vec3(i + 0.5, j + 0.5, k + 0.5); }

  // Uncovered samples inside the ball; with mark, they become covered.
  long long cover(const Vec3& c, double r, bool mark) {
    std::array<int, 3> first{}, last{};
    for (int a = 0; a < 3; ++a) {
      first[a] = std::max(0, static_cast<int>(std::floor((c[a] - r - origin_[a]) / spacing_ - 0.5)));
      last[a] = std::min(n_[a] - 1, static_cast<int>(std::ceil((c[a] + r - origin_[a]) / spacing_ - 0.5)));
      if (first[a] > last[a]) return 0;
    }
    const double r2 = r * r;
    long long count = 0;
    for (int bk = first[2] / kBrick; bk <= last[2] / kBrick; ++bk)
      for (int bj = first[1] / kBrick; bj <= last[1] / kBrick; ++bj)
        for (int bi = first[0] / kBrick; bi <= last[0] / kBrick; ++bi) {
          const std::size_t b = (static_cast<std::size_t>(bk) * bricks_[1] + bj) * bricks_[0] + bi;
          if (brick_count_[b] == 0) continue;
          for (int k = std::max(first[2], bk * kBrick); k <= std::min(last[2], bk * kBrick + kBrick - 1); ++k)
            for (int j = std::max(first[1], bj * kBrick); j <= std::min(last[1], bj * kBrick + kBrick - 1);
                 ++j)
              for (int i = std::max(first[0], bi * kBrick); i <= std::min(last[0], bi * kBrick + kBrick - 1);
                   ++i) {
                const std::size_t at = index(i, j, k);
                if (uncovered_[at] == 0 || (point(i, j, k) - c).squaredNorm() > r2) continue;
                ++count;
                if (mark) {
                  uncovered_[at] = 0;
                  --brick_count_[b];
                }
              }
        }
    return count;
  }

 private:
  std::size_t index(int i, int j, int k) const {
    return (static_cast<std::size_t>(k) * n_[1] + j) * n_[0] + i;
  }
  std::size_t brick(int i, int j, int k) const {
    return (static_cast<std::size_t>(k / kBrick) * bricks_[1] + j / kBrick) * bricks_[0] + i / kBrick;
  }

  double spacing_ = 0.0;
  std::array<int, 3> n_{}, bricks_{};
  Vec3 origin_ = Vec3::Zero();
  std::vector<unsigned char> uncovered_;
  std::vector<int> brick_count_;
  long long inside_ = 0;
};

}  // namespace

SphereFit fit_spheres_in_convex_mesh(const std::vector<Vec3>& vertices,
                                     const std::vector<std::array<int, 3>>& triangles,
                                     const SphereFitSettings& settings, const std::string& label) {
  if (settings.sphere_count < 1) throw InputError(label + ": the number of spheres must be at least 1");
  if (settings.grid_cells < 4 || settings.grid_cells > 1024)
    throw InputError(label + ": grid cells must lie in [4, 1024]");
  if (settings.candidate_stride < 1) throw InputError(label + ": candidate stride must be at least 1");
  if (!(settings.min_radius >= 0.0) || !std::isfinite(settings.min_radius))
    throw InputError(label + ": minimum radius must be finite and non-negative");

  SphereFit fit;
  const ConvexPlanes planes = convex_planes(vertices, triangles, label, &fit.polyhedron_volume);
  Vec3 lo = vertices[0], hi = vertices[0];
  for (const Vec3& v : vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  CoverageGrid grid(planes, lo, hi, settings.grid_cells);
  fit.sample_spacing = grid.spacing();
  const double s = grid.spacing();

  struct Candidate {
    Vec3 centre;
    double radius;
  };
  std::vector<Candidate> candidates;
  // Candidates on a lattice through the centre of the bounding box, so a symmetric mesh gets symmetric
  // candidates and its centre among them.
  const double step = settings.candidate_stride * s;
  const Vec3 middle = 0.5 * (lo + hi);
  std::array<int, 3> reach{};
  for (int a = 0; a < 3; ++a) reach[a] = static_cast<int>(std::floor(0.5 * (hi[a] - lo[a]) / step));
  for (int k = -reach[2]; k <= reach[2]; ++k)
    for (int j = -reach[1]; j <= reach[1]; ++j)
      for (int i = -reach[0]; i <= reach[0]; ++i) {
        const Vec3 c = middle + step * Vec3(i, j, k);
        const double r = planes.depth(c);
        if (r > 0.0 && r >= settings.min_radius) candidates.push_back({c, r});
      }

  // Queue entries: (gain or an upper bound of it, -index, round it was computed in). A ball of radius r
  // holds at most 4/3 pi (r + s sqrt(3)/2)^3 / s^3 sample points (each sample's cell lies in the grown ball).
  using Entry = std::tuple<double, int, int>;
  std::priority_queue<Entry> queue;
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    const double grown = candidates[c].radius + 0.5 * std::sqrt(3.0) * s;
    queue.emplace(4.0 / 3.0 * kPi * std::pow(grown / s, 3), -static_cast<int>(c), -1);
  }

  const auto gain_at = [&](const Vec3& c) -> long long {
    const double r = planes.depth(c);
    if (!(r > 0.0) || r < settings.min_radius) return -1;
    return grid.cover(c, r, false);
  };

  for (int round = 0; round < settings.sphere_count; ++round) {
    int chosen = -1;
    while (!queue.empty()) {
      auto [gain, minus_index, computed] = queue.top();
      queue.pop();
      if (computed == round) {
        chosen = -minus_index;
        break;
      }
      const long long exact =
          grid.cover(candidates[-minus_index].centre, candidates[-minus_index].radius, false);
      if (exact > 0) queue.emplace(static_cast<double>(exact), minus_index, round);
    }
    if (chosen < 0) {
      throw InputError(
          label + ": cannot place " + std::to_string(settings.sphere_count) + " sub-spheres; only " +
          std::to_string(round) + " add uncovered volume (no candidate sphere, centres every " +
          format_general(step, 3) + " m" +
          (settings.min_radius > 0.0 ? " with radius >= " + format_general(settings.min_radius, 4) + " m"
                                     : std::string()) +
          ", covers a sample of the " + std::to_string(grid.cells(0)) + "x" + std::to_string(grid.cells(1)) +
          "x" + std::to_string(grid.cells(2)) + " grid left); ask for fewer spheres or a finer grid");
    }
    // Its gain this round still bounds its later gains, so it goes back as a stale entry.
    queue.emplace(
        static_cast<double>(grid.cover(candidates[chosen].centre, candidates[chosen].radius, false)), -chosen,
        -1);
    Vec3 centre = candidates[chosen].centre;
    long long best = gain_at(centre);
    // Pattern search over the 26 lattice directions: moving one axis at a time stalls where the
    // inscribed radius is limited by two faces at once (a cube's centre approached along a diagonal).
    for (double move = 0.5 * step; move >= s / 8.0; move *= 0.5) {
      for (bool moved = true; moved;) {
        moved = false;
        for (int d = 0; d < 27; ++d) {
          if (d == 13) continue;
          const Vec3 trial = centre + move * Vec3(d % 3 - 1, (d / 3) % 3 - 1, d / 9 - 1);
          const long long g = gain_at(trial);
          if (g > best) {
            best = g;
            centre = trial;
            moved = true;
          }
        }
      }
    }
    const double radius = planes.depth(centre);
    grid.cover(centre, radius, true);
    fit.spheres.push_back({centre, radius});
  }
  return fit;
}

}  // namespace polydem
