#include "polydem/broad_phase.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "polydem/geometry.hpp"

namespace polydem {

namespace {

// Runs visit(i, emit) for every body in parallel, twice: once to count what it emits, once to store it,
// so items come out grouped by body in body order (offsets[i] .. offsets[i + 1]) for any thread count.
template <class Item, class Visit>
void collect_per_body(std::size_t n, const Parallelism& parallel, std::vector<std::uint32_t>& offsets,
                      std::vector<Item>& items, const Visit& visit) {
  offsets.assign(n + 1, 0);
  parallel.parallel_for(n, 64, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      std::uint32_t count = 0;
      visit(i, [&](const Item&) { ++count; });
      offsets[i + 1] = count;
    }
  });
  for (std::size_t i = 0; i < n; ++i) offsets[i + 1] += offsets[i];
  items.resize(offsets[n]);
  parallel.parallel_for(n, 64, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      std::uint32_t at = offsets[i];
      visit(i, [&](const Item& item) { items[at++] = item; });
    }
  });
}

}  // namespace

BroadPhase::BroadPhase(const Scene& scene) : skin_(scene.skin), wall_prism_depth_(wall_prism_depth(scene)) {
  domain_lo_ = Vec3::Constant(std::numeric_limits<double>::infinity());
  domain_hi_ = -domain_lo_;
  for (const Wall& w : scene.walls) {
    for (const Vec3& v : w.vertices) {
      domain_lo_ = domain_lo_.cwiseMin(v).cwiseMin(v + w.motion.displacement);
      domain_hi_ = domain_hi_.cwiseMax(v).cwiseMax(v + w.motion.displacement);
    }
  }
  for (const BodyInit& b : scene.bodies) {
    domain_lo_ = domain_lo_.cwiseMin(b.position);
    domain_hi_ = domain_hi_.cwiseMax(b.position);
  }
  if (!domain_lo_.allFinite()) domain_lo_ = domain_hi_ = Vec3::Zero();
}

bool BroadPhase::needs_rebuild(const World& world) const {
  if (!valid_) return true;
  const double limit_sq = 0.25 * skin_ * skin_;
  for (std::size_t w = 0; w < world.wall_offset.size(); ++w) {
    if ((world.wall_offset[w] - reference_wall_offset_[w]).squaredNorm() > limit_sq) return true;
  }
  const std::size_t n = world.body_count();
  const double limit = 0.5 * skin_;
  for (std::size_t i = 0; i < n; ++i) {
    const double moved_sq = (world.position[i] - reference_position_[i]).squaredNorm();
    if (moved_sq > limit_sq) return true;
    if (world.rotates[i] && std::sqrt(moved_sq) + turn_bound(world, i) > limit) return true;
  }
  return false;
}

// A rotating body's contact spheres move by up to the chord 2 R sin(theta/2) more than its centre, and
// for unit quaternions of the same hemisphere 2 sin(theta/2) <= 2 |q - q0|: a bound without trigonometry.
double BroadPhase::turn_bound(const World& world, std::size_t i) const {
  const Quat& q = world.orientation[i];
  const Quat& q0 = reference_orientation_[i];
  const double sign = q.dot(q0) < 0.0 ? -1.0 : 1.0;
  const double dq = (q.coeffs() - sign * q0.coeffs()).norm();
  return 2.0 * world.radius[i] * dq;
}

void BroadPhase::update_motion(const World& world, const Parallelism& parallel) {
  if (world.contacts.cluster.size() == 0) return;
  lists_.moved.resize(world.body_count());
  parallel.parallel_for(world.body_count(), 512, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const double shift = (world.position[i] - reference_position_[i]).norm();
      lists_.moved[i] = world.rotates[i] ? shift + turn_bound(world, i) : shift;
    }
  });
}

void BroadPhase::rebuild(World& world, const std::vector<Wall>& walls,
                         const std::vector<ShapeTemplate>& templates, const Parallelism& parallel) {
  bin_bodies(world);
  PairCandidates by_kind = candidate_pairs(world, parallel);
  world.contacts.merge(std::move(by_kind));
  file_pair_slots(world);
  find_wall_triangles(world, walls, parallel);
  find_cluster_element_pairs(world, templates, parallel);
  reference_position_ = world.position;
  reference_orientation_ = world.orientation;
  reference_wall_offset_ = world.wall_offset;
  valid_ = true;
}

// The cell grid over the domain, cells at least one body diameter plus the skin wide; bodies outside it
// (falling out of the orifice) go to the border cells.
void BroadPhase::bin_bodies(const World& world) {
  const std::size_t n = world.body_count();
  double max_radius = 0.0;
  for (double r : world.radius) max_radius = std::max(max_radius, r);
  cell_ = std::max(2.0 * max_radius + skin_, 1e-6);
  const Vec3 extent = domain_hi_ - domain_lo_;
  for (int k = 0; k < 3; ++k) dims_[k] = std::clamp(static_cast<int>(extent[k] / cell_) + 1, 1, 1024);
  const std::size_t cells = static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2];
  auto cell_coord = [&](const Vec3& p, int k) {
    return std::clamp(static_cast<int>(std::floor((p[k] - domain_lo_[k]) / cell_)), 0, dims_[k] - 1);
  };
  body_cell_.resize(n);
  cell_start_.assign(cells + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& p = world.position[i];
    const std::size_t c =
        (static_cast<std::size_t>(cell_coord(p, 2)) * dims_[1] + cell_coord(p, 1)) * dims_[0] +
        cell_coord(p, 0);
    body_cell_[i] = static_cast<std::uint32_t>(c);
    ++cell_start_[c + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_bodies_.resize(n);
  std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) cell_bodies_[fill[body_cell_[i]]++] = static_cast<std::uint32_t>(i);
}

// Every pair within reach (bounding spheres plus the skin), sorted by (a, b), split by pair kind
// (pair_kind.hpp) keeping that order within each list.
PairCandidates BroadPhase::candidate_pairs(const World& world, const Parallelism& parallel) {
  const int* dims = dims_;
  // Visits the partners j > i of body i within reach, in increasing j.
  auto for_each_partner = [&](std::size_t i, auto&& emit) {
    const std::uint32_t c = body_cell_[i];
    const int cx = c % dims[0], cy = (c / dims[0]) % dims[1], cz = c / (dims[0] * dims[1]);
    thread_local std::vector<std::uint32_t> found;
    found.clear();
    for (int dz = -1; dz <= 1; ++dz) {
      const int z = cz + dz;
      if (z < 0 || z >= dims[2]) continue;
      for (int dy = -1; dy <= 1; ++dy) {
        const int y = cy + dy;
        if (y < 0 || y >= dims[1]) continue;
        for (int dx = -1; dx <= 1; ++dx) {
          const int x = cx + dx;
          if (x < 0 || x >= dims[0]) continue;
          const std::size_t nc = (static_cast<std::size_t>(z) * dims[1] + y) * dims[0] + x;
          for (std::uint32_t k = cell_start_[nc]; k < cell_start_[nc + 1]; ++k) {
            const std::uint32_t j = cell_bodies_[k];
            if (j <= i) continue;
            const double reach = world.radius[i] + world.radius[j] + skin_;
            if ((world.position[j] - world.position[i]).squaredNorm() < reach * reach) found.push_back(j);
          }
        }
      }
    }
    std::sort(found.begin(), found.end());
    for (std::uint32_t j : found) emit(j);
  };
  struct Candidate {
    std::uint32_t a, b;
  };
  std::vector<Candidate> candidates;
  collect_per_body(world.body_count(), parallel, counts_, candidates, [&](std::size_t i, auto&& emit) {
    for_each_partner(i, [&](std::uint32_t j) { emit(Candidate{static_cast<std::uint32_t>(i), j}); });
  });
  PairCandidates by_kind;
  for (const auto [a, b] : candidates) {
    CandidatePairs& list = by_kind[index_of(pair_kind(world.kind[a], world.kind[b]))];
    list.a.push_back(a), list.b.push_back(b);
  }
  return by_kind;
}

// Body -> force slots of its pairs, in slot order (SlotLayout).
void BroadPhase::file_pair_slots(const World& world) {
  const std::size_t n = world.body_count();
  const SlotLayout layout = world.contacts.slot_layout();
  lists_.pair_offset.assign(n + 1, 0);
  world.contacts.for_each_pair_list([&](PairKind, const auto& list) {
    for (std::size_t p = 0; p < list.size(); ++p)
      ++lists_.pair_offset[list.a[p] + 1], ++lists_.pair_offset[list.b[p] + 1];
  });
  for (std::size_t i = 0; i < n; ++i) lists_.pair_offset[i + 1] += lists_.pair_offset[i];
  lists_.pair_refs.resize(lists_.pair_offset[n]);
  std::vector<std::uint32_t> fill(lists_.pair_offset.begin(), lists_.pair_offset.end() - 1);
  world.contacts.for_each_pair_list([&](PairKind k, const auto& list) {
    const std::size_t first = layout.pair_slot(k);
    for (std::size_t p = 0; p < list.size(); ++p) {
      lists_.pair_refs[fill[list.a[p]]++] = static_cast<std::uint32_t>(first + 2 * p);
      lists_.pair_refs[fill[list.b[p]]++] = static_cast<std::uint32_t>(first + 2 * p + 1);
    }
  });
}

// Wall triangles within reach of each body, at the walls' current pose.
void BroadPhase::find_wall_triangles(const World& world, const std::vector<Wall>& walls,
                                     const Parallelism& parallel) {
  auto for_each_triangle = [&](std::size_t i, auto&& emit) {
    const Vec3& p = world.position[i];
    // Polyhedra meet wall prisms, which reach behind the triangle (polyhedron_wall.hpp).
    const double reach =
        world.radius[i] + skin_ + (world.kind[i] == ShapeKind::kPolyhedron ? wall_prism_depth_ : 0.0);
    for (std::size_t w = 0; w < walls.size(); ++w) {
      const Wall& wall = walls[w];
      const Vec3 local = p - world.wall_offset[w];
      for (std::size_t t = 0; t < wall.triangles.size(); ++t) {
        const auto& tri = wall.triangles[t];
        const Vec3& a = wall.vertices[tri[0]];
        const Vec3& b = wall.vertices[tri[1]];
        const Vec3& c = wall.vertices[tri[2]];
        const Vec3 lo = a.cwiseMin(b).cwiseMin(c).array() - reach;
        const Vec3 hi = a.cwiseMax(b).cwiseMax(c).array() + reach;
        if ((local.array() < lo.array()).any() || (local.array() > hi.array()).any()) continue;
        if ((closest_point_on_triangle(local, a, b, c).point - local).squaredNorm() < reach * reach)
          emit(WallTriangleRef{static_cast<std::uint32_t>(w), static_cast<std::uint32_t>(t)});
      }
    }
  };
  collect_per_body(world.body_count(), parallel, lists_.wall_offset, lists_.wall_refs, for_each_triangle);
}

// The sub-sphere pairs of every cluster pair within reach, in increasing (ka, kb). Each contact sphere
// is first held against the other body's bounding sphere grown by the skin. Both tests are the
// necessary condition of a touch before the next rebuild (each sphere moves by at most half the skin),
// so the kernel's exact test sees every pair that can touch, in the order it always visited them.
void BroadPhase::find_cluster_element_pairs(const World& world, const std::vector<ShapeTemplate>& templates,
                                            const Parallelism& parallel) {
  const PairList<PointSprings>& pairs = world.contacts.cluster;
  const double skin = skin_;
  auto centers_of = [&](std::uint32_t i) {
    return world.kind[i] == ShapeKind::kCluster ? &world.element_position[world.element_begin[i]]
                                                : &world.position[i];
  };
  struct ElementPair {
    std::uint32_t key;
    float gap;
  };
  auto for_each_element_pair = [&](std::size_t p, auto&& emit) {
    const std::uint32_t a = pairs.a[p], b = pairs.b[p];
    const Vec3* ca = centers_of(a);
    const Vec3* cb = centers_of(b);
    const std::vector<double>& ra = templates[world.template_index[a]].sphere_radii;
    const std::vector<double>& rb = templates[world.template_index[b]].sphere_radii;
    thread_local std::vector<std::uint16_t> near_a;
    near_a.clear();
    for (std::size_t kb = 0; kb < rb.size(); ++kb) {
      const double reach = rb[kb] + world.radius[a] + skin;
      if ((cb[kb] - world.position[a]).squaredNorm() < reach * reach)
        near_a.push_back(static_cast<std::uint16_t>(kb));
    }
    for (std::size_t ka = 0; ka < ra.size(); ++ka) {
      const double to_b = ra[ka] + world.radius[b] + skin;
      if ((ca[ka] - world.position[b]).squaredNorm() >= to_b * to_b) continue;
      for (const std::uint16_t kb : near_a) {
        const double touch = ra[ka] + rb[kb], reach = touch + skin;
        const double dist_sq = (cb[kb] - ca[ka]).squaredNorm();
        if (dist_sq >= reach * reach) continue;
        // Rounded down, and by a relative 1e-6 more, so that the kernel's skip is never wrong by rounding.
        const double gap = (std::sqrt(dist_sq) - touch) - 1e-6 * reach;
        float low = static_cast<float>(gap);
        if (static_cast<double>(low) > gap)
          low = std::nextafter(low, -std::numeric_limits<float>::infinity());
        emit(ElementPair{static_cast<std::uint32_t>(ka << 16 | kb), low});
      }
    }
  };
  std::vector<ElementPair> found;
  collect_per_body(pairs.size(), parallel, lists_.cluster_offset, found, for_each_element_pair);
  // Each pair's list by increasing gap (then key: a total order), so the kernel reads only the prefix
  // its bodies' motion may have closed and stops at the first gap beyond it.
  parallel.parallel_for(pairs.size(), 64, [&](std::size_t begin, std::size_t end) {
    for (std::size_t p = begin; p < end; ++p)
      std::sort(found.begin() + lists_.cluster_offset[p], found.begin() + lists_.cluster_offset[p + 1],
                [](const ElementPair& x, const ElementPair& y) {
                  return x.gap < y.gap || (x.gap == y.gap && x.key < y.key);
                });
  });
  lists_.cluster_element_pairs.resize(found.size());
  lists_.cluster_element_gap.resize(found.size());
  for (std::size_t e = 0; e < found.size(); ++e)
    lists_.cluster_element_pairs[e] = found[e].key, lists_.cluster_element_gap[e] = found[e].gap;
}

}  // namespace polydem
