#include "sphere_fit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <queue>
#include <tuple>

#include "polydem/error.hpp"

namespace polydem {

namespace {

std::string format_general(double v, int digits) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.*g", digits, v);
  return buffer;
}

}  // namespace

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
