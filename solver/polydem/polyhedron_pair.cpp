#include "polydem/polyhedron_pair.hpp"

#include <algorithm>
#include <atomic>
#include <limits>
#include <optional>

#include "polydem/body_pose.hpp"
#include "polydem/contact_assembler.hpp"
#include "polydem/polyhedron_patch.hpp"

namespace polydem {

namespace {

struct Scratch {
  ContactPointScratch points_scratch;
  std::vector<ContactPoint> points;
  std::vector<PatchPoint> patch;
  std::vector<WorldFace> faces_a, faces_b;
  PointSprings fresh;
};

Vec3 centroid(const std::vector<ContactPoint>& points, ContactPointSource only, bool filter) {
  Vec3 sum = Vec3::Zero();
  int n = 0;
  for (const ContactPoint& p : points) {
    if (filter && p.source != only) continue;
    sum += p.position;
    ++n;
  }
  return n > 0 ? Vec3(sum / n) : Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
}

struct PairCounts {
  std::int64_t candidates = 0, queries = 0, touching = 0, points = 0;
};

// The geometry phase of pair p: bounding spheres, the last plane, the plane search, the contact points
// (into scratch.points). Returns the plane when the bodies overlap; otherwise resets what the pair keeps
// and returns nothing.
std::optional<CommonPlane> touching_plane(World& w, const PolyhedronView& va, const PolyhedronView& vb,
                                          std::size_t p, const PolyhedronContact& settings, Scratch& scratch,
                                          PairCounts& counts) {
  PairList<PolyhedronHistory>& pairs = w.contacts.polyhedron;
  const std::uint32_t a = pairs.a[p], b = pairs.b[p];
  PlaneHistory& h = pairs.history[p].plane;
  PointSprings& springs = pairs.history[p].springs;
  ++counts.candidates;
  // Apart along the last plane (or the centroid line): apart, no search needed.
  const Vec3 last = h.valid ? h.warm.normal : Vec3((w.position[b] - w.position[a]).normalized());
  double last_gap = 0.0;
  if (apart_along(va, vb, last, last_gap)) {
    h.warm.normal = last, h.warm.gap = last_gap, h.valid = 1;
    springs.clear();
    return std::nullopt;
  }
  const CommonPlane plane = find_common_plane(va, vb, settings.plane, h.valid ? &h.warm : nullptr);
  ++counts.queries;
  h.warm = warm_start(plane), h.valid = 1;
  if (plane.gap >= 0.0) {
    springs.clear();
    return std::nullopt;
  }
  find_contact_points(va, vb, plane, settings.points, scratch.points_scratch, scratch.points);
  if (scratch.points.empty()) return std::nullopt;  // cannot happen: it falls back to the plane point
  ++counts.touching;
  counts.points += static_cast<std::int64_t>(scratch.points.size());
  return plane;
}

// The force phase: the points as the assembler's, by approach #1 or #2 (polyhedron_pair.hpp).
template <class Law>
void assemble(ContactAssembler<Law>& contact, const World& w, std::size_t a, std::size_t b,
              const PolyhedronView& va, const PolyhedronView& vb, const CommonPlane& plane,
              const PolyhedronContact& settings, MultiContact mode, const KeyedSprings& springs,
              Scratch& scratch) {
  const std::vector<ContactPoint>& points = scratch.points;
  const double reach = w.radius[a] + w.radius[b];
  ForcePoint point;
  point.normal = plane.normal;
  point.overlap = -plane.gap;
  point.radius = w.radius[a] * w.radius[b] / reach;
  const auto emit = [&](const Vec3& at, const Vec3& lever_a, const Vec3& lever_b) {
    point.lever_a = lever_a, point.lever_b = lever_b;
    point.relative_velocity = relative_velocity(w.velocity[a], w.angular_velocity[a], at - w.position[a],
                                                w.velocity[b], w.angular_velocity[b], at - w.position[b]);
    contact.add(point, springs);
  };
  const double count = static_cast<double>(points.size());
  if (settings.points.method == ContactPointMethod::kPenetratingVertices) {
    // Approach #1 as the paper has it: one overlap for every point, one force from the law at the
    // centroid of all points with one spring, and each body at the centroid of its own penetrating
    // vertices (a body with none, possible only within the tolerances, takes the common centroid). The sum
    // counts every point: the weight is the point count.
    const Vec3 c = centroid(points, ContactPointSource::kPlanePoint, false);
    Vec3 ca = centroid(points, ContactPointSource::kVertexOfA, true);
    Vec3 cb = centroid(points, ContactPointSource::kVertexOfB, true);
    if (!ca.allFinite()) ca = c;
    if (!cb.allFinite()) cb = c;
    contact.begin_group(GroupRule::kWeightedMean, 1.0);
    point.key = 0;
    point.weight = mode == MultiContact::kSum ? count : 1.0;
    emit(c, ca - w.position[a], cb - w.position[b]);
    contact.end_group();
    return;
  }
  // Approach #2: the weighted mean of the point forces (polyhedron_patch.hpp); the sum scales it by the
  // point count.
  const double tolerance = settings.points.inside_tolerance * reach;
  scratch.patch.clear();
  double total = 0.0;
  if (points.size() == 1) {
    // A lone point takes the whole force whatever its weight (w / w and 1 / 1 are both exactly 1), so
    // its weight, and the faces it needs, are not computed.
    scratch.patch.push_back(PatchPoint{points[0].position, 1.0, point_key(points[0])});
    total = 1.0;
  } else {
    world_faces(va, plane.normal, scratch.faces_a);
    world_faces(vb, plane.normal, scratch.faces_b);
    for (const ContactPoint& pt : points) {
      const double weight = overlap_along_normal(scratch.faces_a, scratch.faces_b, pt.position, tolerance);
      scratch.patch.push_back(PatchPoint{pt.position, weight, point_key(pt)});
      total += weight;
    }
  }
  if (!(total > 0.0)) {
    for (PatchPoint& pt : scratch.patch) pt.weight = 1.0;
  }
  total = 0.0;
  for (const PatchPoint& pt : scratch.patch) total += pt.weight;
  contact.begin_group(GroupRule::kWeightedMean, total, mode == MultiContact::kSum ? count : 1.0);
  for (const PatchPoint& pt : scratch.patch) {
    point.weight = pt.weight, point.key = pt.key;
    emit(pt.position, pt.position - w.position[a], pt.position - w.position[b]);
  }
  contact.end_group();
}

struct PolyhedronPair {
  template <class Law>
  static void collide(World& w, const StepContext& ctx, KernelOutput& out) {
    PairList<PolyhedronHistory>& pairs = w.contacts.polyhedron;
    if (pairs.size() == 0) return;
    const std::vector<ShapeTemplate>& templates = ctx.scene.templates;
    const ContactTable<Law>& table = ctx.tables.get<Law>();
    const PolyhedronContact& settings = ctx.scene.polyhedron_contact;
    const double max_fraction = out.guard.max_fraction();
    std::atomic<std::int64_t> candidates{0}, queries{0}, touching{0}, point_count{0};
    ctx.parallel.parallel_for(pairs.size(), 16, [&](std::size_t begin, std::size_t end) {
      thread_local Scratch scratch;
      PairCounts counts;
      for (std::size_t p = begin; p < end; ++p) {
        const std::uint32_t a = pairs.a[p], b = pairs.b[p];
        write_apart(out.slots, p);
        // Two sleeping bodies: not evaluated, plane and springs kept.
        if (w.asleep[a] & w.asleep[b]) continue;
        const double reach = w.radius[a] + w.radius[b];
        if ((w.position[b] - w.position[a]).squaredNorm() >= reach * reach) {
          pairs.history[p].plane = PlaneHistory{};
          pairs.history[p].springs.clear();
          continue;
        }
        const PolyhedronView va = polyhedron_view(w, templates[w.template_index[a]], a);
        const PolyhedronView vb = polyhedron_view(w, templates[w.template_index[b]], b);
        const std::optional<CommonPlane> plane = touching_plane(w, va, vb, p, settings, scratch, counts);
        if (!plane) continue;
        if (-plane->gap > max_fraction * std::min(w.radius[a], w.radius[b])) out.guard.report(p);
        PointSprings& springs = pairs.history[p].springs;
        scratch.fresh.clear();
        ContactAssembler<Law> contact(table.between(w.template_index[a], w.template_index[b]), ctx.dt);
        assemble(contact, w, a, b, va, vb, *plane, settings, ctx.scene.multi_contact,
                 KeyedSprings{springs.data(), springs.size(), &scratch.fresh}, scratch);
        springs.assign(scratch.fresh.begin(), scratch.fresh.end());
        contact.write_pair(out.slots, p);
      }
      candidates += counts.candidates, queries += counts.queries, touching += counts.touching,
          point_count += counts.points;
    });
    out.work.candidates += candidates, out.work.plane_queries += queries, out.work.touching += touching,
        out.work.contact_points += point_count;
  }
};

}  // namespace

LawKernels polyhedron_pair_kernels() {
  return law_kernels<PolyhedronPair>();
}

}  // namespace polydem
