#include "polydem/cluster_shape.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <istream>
#include <limits>
#include <sstream>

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

// Sizes a template may use, in its own units (before particles.shape_scale): far beyond any unit a
// template is written in, and within them the volume (r^3) and second moments (r^5) stay normal doubles.
// Outside them 1e300 gave an infinite volume and 1e-120 a zero one that kept the octree busy for minutes
// (found by fuzz/cluster_file_fuzzer.cpp).
constexpr double kSmallestSize = 1e-30;
constexpr double kLargestSize = 1e30;

void check_spheres(const std::vector<SubSphere>& spheres, const std::string& label) {
  if (spheres.empty()) throw InputError(label + ": a cluster needs at least one sub-sphere");
  for (std::size_t i = 0; i < spheres.size(); ++i) {
    const SubSphere& s = spheres[i];
    if (!s.centre.allFinite() || !std::isfinite(s.radius) || !(s.radius > 0.0))
      throw InputError(label + ": sub-sphere " + std::to_string(i) +
                       " needs a finite centre and a positive, finite radius");
    if (!(s.radius >= kSmallestSize && s.radius <= kLargestSize) ||
        s.centre.cwiseAbs().maxCoeff() > kLargestSize)
      throw InputError(label + ": sub-sphere " + std::to_string(i) +
                       " needs a radius in [1e-30, 1e30] and centre coordinates within +-1e30 (the "
                       "template's own units; scale it with particles.shape_scale)");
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

}  // namespace polydem
