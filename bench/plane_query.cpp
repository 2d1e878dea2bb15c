// bench-plane-query: cost per query of the common-plane searches (Cundall, FCP; new contact and warm
// start) and of the contact points (#1, #2), with each plane's gap error against the exact brute force
// (tests/solver/common_plane_brute_force.hpp), so speed-ups are read at a stated accuracy.
//
// Pairs: synthetic (random orientations, B placed along the exact optimal normal so that the true gap is
// -U(0, overlap) * r, r the bounding radius, as in a dense bed), or every touching pair of a polydem
// particle frame (--frame). A warm start is the plane of the same pair one step earlier: each body is
// moved back by v dt and turned back by w dt (|v| = --speed, |w| = --spin, random directions), the
// previous plane is found there by cold FCP (exact to rounding, so Cundall warm starts from the exact
// previous plane too), and the query runs on the current pose.
//
// Timing: every query is timed on its own (steady_clock, its overhead subtracted) in `--reps` sweeps
// over all pairs; per pair the fastest sweep counts (interrupts only ever add). Median and mean are over
// pairs; "sweep" is the fastest whole sweep divided by the pair count (no per-query clock reads).
#include <vtkCellArray.h>
#include <vtkDataArray.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkIdList.h>
#include <vtkIntArray.h>
#include <vtkLongLongArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <algorithm>
#include <array>
#include <boost/program_options.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "common_plane_brute_force.hpp"
#include "polydem/contact_points.hpp"

namespace po = boost::program_options;
using namespace polydem;
using Clock = std::chrono::steady_clock;

namespace {

struct Pose {
  Vec3 position = Vec3::Zero();
  Mat3 rotation = Mat3::Identity();
};

// One pair, current and previous pose, with world vertices owned here (the solver computes them once
// per body and step, so they are not part of a query).
struct Pair {
  const PolyhedronShape* a = nullptr;
  const PolyhedronShape* b = nullptr;
  std::vector<Vec3> wa, wb, prev_wa, prev_wb;
  PolyhedronView va, vb;
  CommonPlane previous;  // cold FCP one step earlier
  CommonPlane plane;     // cold FCP now, for the contact points
  BruteForce exact;      // current pose
  double scale = 0.0;    // r_A + r_B
};

struct Motion {
  double dt = 1e-5;       // s
  double speed = 1.0;     // m/s
  double spin = 10.0;     // rad/s
  double overlap = 0.02;  // max true overlap / bounding radius (synthetic pairs)
};

Pose step_back(const Pose& p, SplitMix64& rng, const Motion& m) {
  Pose q;
  q.position = p.position - m.speed * m.dt * random_unit(rng);
  q.rotation = Eigen::AngleAxisd(-m.spin * m.dt, random_unit(rng)).toRotationMatrix() * p.rotation;
  return q;
}

void finish_pair(Pair& pr, const Pose& pa, const Pose& pb, SplitMix64& rng, const Motion& m) {
  pr.va = make_polyhedron_view(*pr.a, pa.position, pa.rotation, pr.wa);
  pr.vb = make_polyhedron_view(*pr.b, pb.position, pb.rotation, pr.wb);
  pr.scale = pr.a->bounding_radius() + pr.b->bounding_radius();
  pr.exact = brute_force(pr.va, pr.vb, 0);
  const Pose qa = step_back(pa, rng, m), qb = step_back(pb, rng, m);
  const PolyhedronView pva = make_polyhedron_view(*pr.a, qa.position, qa.rotation, pr.prev_wa);
  const PolyhedronView pvb = make_polyhedron_view(*pr.b, qb.position, qb.rotation, pr.prev_wb);
  pr.previous = find_common_plane(pva, pvb, CommonPlaneSettings{});
}

// Synthetic pairs: B along a random direction, then moved along the exact optimal normal until the
// exact gap is the target (the optimum can switch features, so a few rounds).
std::vector<std::unique_ptr<Pair>> synthetic_pairs(const PolyhedronShape& shape, int count,
                                                   std::uint64_t seed, const Motion& m) {
  std::vector<std::unique_ptr<Pair>> out;
  SplitMix64 rng(seed);
  for (int k = 0; k < count; ++k) {
    auto pr = std::make_unique<Pair>();
    pr->a = pr->b = &shape;
    Pose pa{Vec3::Zero(), random_rotation(rng)};
    Pose pb{Vec3::Zero(), random_rotation(rng)};
    const double target = -rng.uniform(0.0, m.overlap) * shape.bounding_radius();
    const Vec3 u = random_unit(rng);
    pr->va = make_polyhedron_view(shape, pa.position, pa.rotation, pr->wa);
    pr->vb = make_polyhedron_view(shape, pb.position, pb.rotation, pr->wb);
    pb.position += (target - common_plane_gap(pr->va, pr->vb, u)) * u;
    for (int round = 0; round < 8; ++round) {
      pr->vb = make_polyhedron_view(shape, pb.position, pb.rotation, pr->wb);
      const BruteForce bf = brute_force(pr->va, pr->vb, 0);
      if (std::abs(bf.gap - target) < 1e-12 * shape.bounding_radius()) break;
      pb.position += (target - bf.gap) * bf.normal;
    }
    finish_pair(*pr, pa, pb, rng, m);
    out.push_back(std::move(pr));
  }
  return out;
}

// --- Frames ---------------------------------------------------------------------------------------------

struct FrameBody {
  std::int64_t id = 0;
  int templ = 0;
  Pose pose;
  double bounding_radius = 0.0;
  int point_count = 0;
  std::vector<Vec3> points;  // the cell's world vertices as stored
};

vtkDataArray* required_array(vtkPointData* pd, const char* name, int components, const std::string& path) {
  vtkDataArray* a = pd->GetArray(name);
  if (!a) throw std::runtime_error(path + ": no point array '" + name + "' (not a polyhedron frame?)");
  if (a->GetNumberOfComponents() != components)
    throw std::runtime_error(path + ": point array '" + name + "' has " +
                             std::to_string(a->GetNumberOfComponents()) + " components, expected " +
                             std::to_string(components));
  return a;
}

std::vector<FrameBody> read_frame(const std::string& path) {
  if (!std::filesystem::exists(path)) throw std::runtime_error(path + ": no such file");
  vtkNew<vtkXMLUnstructuredGridReader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  vtkUnstructuredGrid* grid = reader->GetOutput();
  if (!grid || grid->GetNumberOfCells() == 0) throw std::runtime_error(path + ": no cells");
  vtkPointData* pd = grid->GetPointData();
  vtkDataArray* id = required_array(pd, "id", 1, path);
  vtkDataArray* templ = required_array(pd, "template", 1, path);
  vtkDataArray* center = required_array(pd, "center", 3, path);
  vtkDataArray* orientation = required_array(pd, "orientation", 4, path);
  vtkDataArray* radius = required_array(pd, "bounding_radius", 1, path);
  std::vector<FrameBody> bodies;
  vtkNew<vtkIdList> ids;
  for (vtkIdType c = 0; c < grid->GetNumberOfCells(); ++c) {
    if (grid->GetCellType(c) != VTK_POLYHEDRON)
      throw std::runtime_error(path + ": cell " + std::to_string(c) + " is not a VTK_POLYHEDRON");
    grid->GetCellPoints(c, ids);
    FrameBody b;
    const vtkIdType p0 = ids->GetId(0);
    b.id = static_cast<std::int64_t>(id->GetTuple1(p0));
    b.templ = static_cast<int>(templ->GetTuple1(p0));
    double x[4];
    center->GetTuple(p0, x);
    b.pose.position = Vec3(x[0], x[1], x[2]);
    orientation->GetTuple(p0, x);
    b.pose.rotation = Quat(x[0], x[1], x[2], x[3]).normalized().toRotationMatrix();
    b.bounding_radius = radius->GetTuple1(p0);
    b.point_count = static_cast<int>(ids->GetNumberOfIds());
    for (vtkIdType k = 0; k < ids->GetNumberOfIds(); ++k) {
      double p[3];
      grid->GetPoint(ids->GetId(k), p);
      b.points.emplace_back(p[0], p[1], p[2]);
    }
    bodies.push_back(std::move(b));
  }
  return bodies;
}

// Writes bodies (pairs laid out far apart) in the frame format, for the reader's self-check.
void write_frame(const std::string& path, const std::vector<std::unique_ptr<Pair>>& pairs, int templ) {
  vtkNew<vtkUnstructuredGrid> grid;
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  vtkNew<vtkLongLongArray> id;
  id->SetName("id");
  vtkNew<vtkIntArray> tp;
  tp->SetName("template");
  vtkNew<vtkDoubleArray> center, orientation, radius;
  center->SetName("center");
  center->SetNumberOfComponents(3);
  orientation->SetName("orientation");
  orientation->SetNumberOfComponents(4);
  radius->SetName("bounding_radius");
  std::int64_t next_id = 0;
  // A cubic grid of pairs with a gap between them, so the frame spans about a metre like a bed (coordinates
  // far from the origin would add their rounding to every gap).
  const double spacing = 3.0 * pairs.front()->scale;
  const int side = static_cast<int>(std::ceil(std::cbrt(static_cast<double>(pairs.size()))));
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const int i = static_cast<int>(k) % side, j = static_cast<int>(k) / side % side,
              l = static_cast<int>(k) / (side * side);
    const Vec3 offset = spacing * Vec3(i, j, l);
    for (const PolyhedronView* v : {&pairs[k]->va, &pairs[k]->vb}) {
      const Quat q(v->rotation);
      const vtkIdType first = points->GetNumberOfPoints();
      for (const Vec3& x : v->vertices) {
        const Vec3 p = x + offset, c = v->position + offset;
        points->InsertNextPoint(p.x(), p.y(), p.z());
        id->InsertNextValue(next_id);
        tp->InsertNextValue(templ);
        center->InsertNextTuple3(c.x(), c.y(), c.z());
        const double qv[4] = {q.w(), q.x(), q.y(), q.z()};
        orientation->InsertNextTuple(qv);
        radius->InsertNextValue(v->shape->bounding_radius());
      }
      std::vector<vtkIdType> pts, faces;
      for (int i = 0; i < v->shape->vertex_count(); ++i) pts.push_back(first + i);
      for (int f = 0; f < v->shape->face_count(); ++f) {
        const auto loop = v->shape->face_loop(f);
        faces.push_back(static_cast<vtkIdType>(loop.size()));
        for (int i : loop) faces.push_back(first + i);
      }
      grid->InsertNextCell(VTK_POLYHEDRON, static_cast<vtkIdType>(pts.size()), pts.data(),
                           v->shape->face_count(), faces.data());
      ++next_id;
    }
  }
  grid->SetPoints(points);
  for (vtkDataArray* a : std::initializer_list<vtkDataArray*>{id, tp, center, orientation, radius})
    grid->GetPointData()->AddArray(a);
  vtkNew<vtkDoubleArray> time;
  time->SetName("time");
  time->InsertNextValue(0.0);
  grid->GetFieldData()->AddArray(time);
  vtkNew<vtkXMLUnstructuredGridWriter> writer;
  writer->SetFileName(path.c_str());
  writer->SetInputData(grid);
  if (writer->Write() != 1) throw std::runtime_error(path + ": write failed");
}

// Pairs of a frame whose bounding spheres overlap and whose exact gap is <= max_gap * (r_A + r_B).
std::vector<std::unique_ptr<Pair>> frame_pairs(const std::vector<FrameBody>& bodies,
                                               const std::map<int, const PolyhedronShape*>& shapes,
                                               double max_gap, std::uint64_t seed, const Motion& m,
                                               double& max_vertex_error) {
  std::vector<std::unique_ptr<Pair>> out;
  SplitMix64 rng(seed);
  max_vertex_error = 0.0;
  for (const FrameBody& b : bodies) {
    const auto it = shapes.find(b.templ);
    if (it == shapes.end())
      throw std::runtime_error("frame: template " + std::to_string(b.templ) +
                               " has no shape (use --templates)");
    const PolyhedronShape& s = *it->second;
    if (b.point_count != s.vertex_count())
      throw std::runtime_error("frame: body " + std::to_string(b.id) + " has " +
                               std::to_string(b.point_count) + " points, its shape " +
                               std::to_string(s.vertex_count()) + " vertices");
    // The frame convention: world vertex = center + R(orientation) * shape vertex (order-free check),
    // relative to what single-precision points can hold at this distance from the origin.
    const double resolution = 1e-6 * (b.pose.position.norm() + s.bounding_radius());
    for (const Vec3& p : b.points) {
      double best = 1e300;
      for (const Vec3& x : s.vertices())
        best = std::min(best, (b.pose.position + b.pose.rotation * x - p).norm());
      max_vertex_error = std::max(max_vertex_error, best / resolution);
    }
  }
  for (std::size_t i = 0; i < bodies.size(); ++i)
    for (std::size_t j = i + 1; j < bodies.size(); ++j) {
      const FrameBody &bi = bodies[i], &bj = bodies[j];
      const PolyhedronShape *si = shapes.at(bi.templ), *sj = shapes.at(bj.templ);
      const double reach = si->bounding_radius() + sj->bounding_radius();
      if ((bi.pose.position - bj.pose.position).squaredNorm() > reach * reach) continue;
      auto pr = std::make_unique<Pair>();
      pr->a = si;
      pr->b = sj;
      finish_pair(*pr, bi.pose, bj.pose, rng, m);
      if (pr->exact.gap > max_gap * pr->scale) continue;
      out.push_back(std::move(pr));
    }
  return out;
}

// --- Timing ---------------------------------------------------------------------------------------------

double clock_overhead_ns() {
  std::vector<double> t(20000);
  for (double& x : t) {
    const auto t0 = Clock::now();
    const auto t1 = Clock::now();
    x = std::chrono::duration<double, std::nano>(t1 - t0).count();
  }
  std::nth_element(t.begin(), t.begin() + t.size() / 2, t.end());
  return t[t.size() / 2];
}

struct Row {
  std::string method, shape;
  double median_ns = 0.0, mean_ns = 0.0, sweep_ns = 0.0;
  double iterations = 0.0;  // mean (or contact points per query)
  double max_err = -1.0;    // max |gap error| / (r_A + r_B); < 0: not a plane query
  int pairs = 0;
};

volatile double g_sink = 0.0;

// Times `query(pair) -> (iterations, gap error / scale)` over all pairs.
template <class Query>
Row time_rows(const std::string& method, const std::string& shape, std::vector<std::unique_ptr<Pair>>& pairs,
              int reps, double overhead, Query query) {
  const std::size_t n = pairs.size();
  std::vector<double> best(n, 1e300);
  double best_sweep = 1e300;
  Row r{method, shape};
  r.pairs = static_cast<int>(n);
  double sink = 0.0;
  for (int rep = 0; rep < reps; ++rep) {
    for (std::size_t k = 0; k < n; ++k) {
      const auto t0 = Clock::now();
      const auto res = query(*pairs[k]);
      const auto t1 = Clock::now();
      sink += res.first;
      best[k] = std::min(best[k], std::chrono::duration<double, std::nano>(t1 - t0).count() - overhead);
      if (rep == 0) {
        r.iterations += res.first;
        r.max_err = std::max(r.max_err, res.second);
      }
    }
    const auto s0 = Clock::now();
    for (std::size_t k = 0; k < n; ++k) sink += query(*pairs[k]).first;
    best_sweep = std::min(best_sweep, std::chrono::duration<double, std::nano>(Clock::now() - s0).count());
  }
  g_sink = sink;
  r.iterations /= static_cast<double>(n);
  for (double x : best) r.mean_ns += x;
  r.mean_ns /= static_cast<double>(n);
  std::nth_element(best.begin(), best.begin() + n / 2, best.end());
  r.median_ns = best[n / 2];
  r.sweep_ns = best_sweep / static_cast<double>(n);
  return r;
}

// Which candidate the warm starts name, and how the warm query settled: a certificate (no round) or a
// round. The certificates only cover some features (the inscribed ball mostly a face against a vertex,
// the parallelepiped box pairs, the swept ball edge-edge planes), so this says where a new one would pay.
void print_warm_mix(const std::string& label, std::vector<std::unique_ptr<Pair>>& pairs,
                    const CommonPlaneSettings& fcp) {
  using F = CommonPlaneFeature;
  const std::pair<F, const char*> kinds[] = {{F::kNone, "none"},
                                             {F::kFaceOfA, "face-A"},
                                             {F::kFaceOfB, "face-B"},
                                             {F::kVertexVertex, "vert-vert"},
                                             {F::kEdgeEdge, "edge-edge"},
                                             {F::kEdgeOfAVertexOfB, "edge-vert"},
                                             {F::kVertexOfAEdgeOfB, "vert-edge"}};
  std::map<F, std::array<int, 2>> count;  // feature -> {warm starts, of those certified}
  for (auto& p : pairs) {
    const CommonPlaneWarmStart ws = warm_start(p->previous);
    const CommonPlane cp = find_common_plane(p->va, p->vb, fcp, &ws);
    auto& c = count[ws.feature];
    ++c[0];
    if (cp.certified) ++c[1];
  }
  std::printf("warm starts %s (%zu): feature share %% (certified %% of them)", label.c_str(), pairs.size());
  const double n = static_cast<double>(pairs.size());
  for (const auto& [kind, name] : kinds)
    if (count.count(kind))
      std::printf(" %s %.1f (%.0f)", name, 100.0 * count[kind][0] / n,
                  100.0 * count[kind][1] / std::max(1, count[kind][0]));
  std::printf("\n");
}

// Row keys for --methods: cundall-new, cundall-warm, cundall-curve, fcp-new, fcp-warm, fcp-warm-ng,
// points1, points2, contact.
void run_set(const std::string& label, std::vector<std::unique_ptr<Pair>>& pairs, int reps, double overhead,
             const std::string& methods, std::vector<Row>& rows) {
  if (pairs.empty()) return;
  auto want = [&](const std::string& key) {
    return methods == "all" || ("," + methods + ",").find("," + key + ",") != std::string::npos;
  };
  CommonPlaneSettings cundall;
  cundall.method = CommonPlaneMethod::kCundall;
  const CommonPlaneSettings fcp;
  // Warm: the previous plane with everything warm_start() keeps, or only its normal and gap.
  enum class Start { kNew, kWarm, kWarmNoCache };
  auto plane_query = [](const CommonPlaneSettings& s, Start start) {
    return [s, start](Pair& p) {
      CommonPlaneWarmStart ws = warm_start(p.previous);
      if (start == Start::kWarmNoCache) ws = {p.previous.normal, p.previous.gap};
      const CommonPlane cp = find_common_plane(p.va, p.vb, s, start == Start::kNew ? nullptr : &ws);
      return std::make_pair(double(cp.iterations), std::abs(p.exact.gap - cp.gap) / p.scale);
    };
  };
  if (want("cundall-new"))
    rows.push_back(time_rows("Cundall new", label, pairs, reps, overhead, plane_query(cundall, Start::kNew)));
  if (want("cundall-warm"))
    rows.push_back(
        time_rows("Cundall warm", label, pairs, reps, overhead, plane_query(cundall, Start::kWarm)));
  // Cundall's cost-accuracy curve: the warm search with ever smaller stopping angles (the start angle
  // of a warm search is the stopping angle, so both shrink), to read FCP against Cundall at equal accuracy.
  if (want("cundall-curve")) {
    for (const double degrees : {1e-3, 1e-4, 1e-5, 1e-6, 1e-7}) {
      CommonPlaneSettings tight = cundall;
      tight.cundall_min_angle = degrees * kPi / 180.0;
      char name[32];
      std::snprintf(name, sizeof name, "Cundall warm %.0e deg", degrees);
      rows.push_back(time_rows(name, label, pairs, reps, overhead, plane_query(tight, Start::kWarm)));
    }
  }
  if (want("fcp-new"))
    rows.push_back(time_rows("FCP new", label, pairs, reps, overhead, plane_query(fcp, Start::kNew)));
  if (want("fcp-warm-ng"))
    rows.push_back(
        time_rows("FCP warm n,g", label, pairs, reps, overhead, plane_query(fcp, Start::kWarmNoCache)));
  if (want("fcp-warm")) {
    rows.push_back(time_rows("FCP warm", label, pairs, reps, overhead, plane_query(fcp, Start::kWarm)));
    print_warm_mix(label, pairs, fcp);
  }
  // Contact points on the exact-to-rounding FCP plane.
  for (auto& p : pairs) p->plane = find_common_plane(p->va, p->vb, fcp);
  ContactPointScratch scratch;
  std::vector<ContactPoint> out;
  out.reserve(64);
  for (ContactPointMethod m :
       {ContactPointMethod::kPenetratingVertices, ContactPointMethod::kInsideVerticesAndEdgeCrossings}) {
    const bool one = m == ContactPointMethod::kPenetratingVertices;
    if (!want(one ? "points1" : "points2")) continue;
    ContactPointSettings cs;
    cs.method = m;
    rows.push_back(time_rows(one ? "points #1" : "points #2", label, pairs, reps, overhead, [&](Pair& p) {
      find_contact_points(p.va, p.vb, p.plane, cs, scratch, out);
      return std::make_pair(double(out.size()), -1.0);
    }));
  }
  // The whole persisting contact: warm FCP, then points #2 on its plane.
  ContactPointSettings cs;
  if (want("contact"))
    rows.push_back(time_rows("FCP warm + #2", label, pairs, reps, overhead, [&](Pair& p) {
      const CommonPlaneWarmStart ws = warm_start(p.previous);
      const CommonPlane cp = find_common_plane(p.va, p.vb, fcp, &ws);
      find_contact_points(p.va, p.vb, cp, cs, scratch, out);
      return std::make_pair(double(out.size()), std::abs(p.exact.gap - cp.gap) / p.scale);
    }));
}

void print_rows(const std::vector<Row>& rows) {
  std::printf("%-22s %-6s %6s %10s %10s %10s %8s %14s %9s\n", "method", "shape", "pairs", "median ns",
              "mean ns", "sweep ns", "iter", "max|err|/(rA+rB)", "speed-up");
  double ref = 0.0;
  for (const Row& r : rows) {
    if (r.method == "Cundall new") ref = r.median_ns;
    char err[32];
    if (r.max_err < 0.0)
      std::snprintf(err, sizeof err, "%14s", "-");
    else
      std::snprintf(err, sizeof err, "%14.2e", r.max_err);
    std::printf("%-22s %-6s %6d %10.1f %10.1f %10.1f %8.2f %s %9.1f\n", r.method.c_str(), r.shape.c_str(),
                r.pairs, r.median_ns, r.mean_ns, r.sweep_ns, r.iterations, err, ref / r.median_ns);
  }
}

std::string shape_name(const std::string& path) {
  return std::filesystem::path(path).stem().string();
}

}  // namespace

int main(int argc, char** argv) {
  po::options_description desc(
      "bench-plane-query [options]\n"
      "Cost per common-plane query and per contact-point query, with the plane's gap error against the exact "
      "brute force.\nOptions");
  const std::string meshes = std::string(POLYDEM_SOURCE_DIR) + "/meshes/";
  desc.add_options()("help,h", "show this help")("shapes",
                                                 po::value<std::string>()->default_value("cube,ps2,ps1"),
                                                 "synthetic pairs of these meshes (meshes/NAME.obj)")(
      "pairs", po::value<int>()->default_value(2000), "synthetic pairs per shape")(
      "reps", po::value<int>()->default_value(5), "timed sweeps over all pairs")(
      "seed", po::value<std::uint64_t>()->default_value(1), "random seed")(
      "overlap", po::value<double>()->default_value(0.02), "max synthetic overlap / bounding radius")(
      "dt", po::value<double>()->default_value(1e-5), "step for the warm start, s")(
      "speed", po::value<double>()->default_value(1.0), "body speed for the warm start, m/s")(
      "spin", po::value<double>()->default_value(10.0), "body spin for the warm start, rad/s")(
      "frame", po::value<std::string>(), "also time every touching pair of this particles_NNNNNN.vtu")(
      "templates", po::value<std::string>(),
      "frame template index -> mesh, e.g. 0=meshes/cube.obj,1=meshes/ps1.obj (default: by vertex count "
      "among cube, ps2, ps1)")("max-gap", po::value<double>()->default_value(0.0),
                               "frame pairs: keep those with exact gap <= this * (r_A + r_B)")(
      "methods", po::value<std::string>()->default_value("all"),
      "rows to time: all, or a list of cundall-new, cundall-warm, cundall-curve (warm Cundall stopping "
      "at 1e-3 ... 1e-7 deg), fcp-new, fcp-warm, fcp-warm-ng, points1, points2, contact")(
      "write-frame", po::value<std::string>(),
      "write the first shape's synthetic pairs as a frame (reader self-check: then pass it to --frame)");
  po::variables_map vm;
  try {
    po::store(po::parse_command_line(argc, argv, desc), vm);
    po::notify(vm);
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n" << desc << "\n";
    return 2;
  }
  if (vm.count("help")) {
    std::cout << desc << "\n";
    return 0;
  }
  try {
    Motion motion;
    motion.dt = vm["dt"].as<double>();
    motion.speed = vm["speed"].as<double>();
    motion.spin = vm["spin"].as<double>();
    motion.overlap = vm["overlap"].as<double>();
    const int count = vm["pairs"].as<int>(), reps = vm["reps"].as<int>();
    const std::uint64_t seed = vm["seed"].as<std::uint64_t>();
    const std::string methods = vm["methods"].as<std::string>();
    std::map<std::string, std::unique_ptr<PolyhedronShape>> shapes;
    auto shape = [&](const std::string& path) -> const PolyhedronShape& {
      auto& s = shapes[path];
      if (!s) s = std::make_unique<PolyhedronShape>(PolyhedronShape::read(path));
      return *s;
    };
    const double overhead = clock_overhead_ns();
    std::printf(
        "bench-plane-query: clock overhead %.1f ns (subtracted); warm start after dt %.3g s at %.3g m/s, "
        "%.3g rad/s; synthetic overlap U(0, %.3g) r\n",
        overhead, motion.dt, motion.speed, motion.spin, motion.overlap);
    std::vector<Row> rows;
    std::vector<std::string> names;
    {
      std::string list = vm["shapes"].as<std::string>();
      for (std::size_t p = 0; !list.empty() && p != std::string::npos;) {
        const std::size_t c = list.find(',', p);
        names.push_back(list.substr(p, c == std::string::npos ? c : c - p));
        p = c == std::string::npos ? c : c + 1;
      }
    }
    for (const std::string& name : names) {
      const PolyhedronShape& s = shape(meshes + name + ".obj");
      auto pairs = synthetic_pairs(s, count, seed, motion);
      if (vm.count("write-frame") && &name == &names.front()) {
        write_frame(vm["write-frame"].as<std::string>(), pairs, 0);
        std::printf("wrote %zu pairs of %s to %s\n", pairs.size(), name.c_str(),
                    vm["write-frame"].as<std::string>().c_str());
      }
      run_set(name, pairs, reps, overhead, methods, rows);
    }
    if (vm.count("frame")) {
      const std::string path = vm["frame"].as<std::string>();
      const std::vector<FrameBody> bodies = read_frame(path);
      std::map<int, const PolyhedronShape*> by_template;
      if (vm.count("templates")) {
        std::string list = vm["templates"].as<std::string>();
        for (std::size_t p = 0; p != std::string::npos;) {
          const std::size_t c = list.find(',', p);
          const std::string item = list.substr(p, c == std::string::npos ? c : c - p);
          const std::size_t eq = item.find('=');
          if (eq == std::string::npos)
            throw std::runtime_error("--templates: expected INDEX=MESH, got " + item);
          by_template[std::stoi(item.substr(0, eq))] = &shape(item.substr(eq + 1));
          p = c == std::string::npos ? c : c + 1;
        }
      } else {
        for (const FrameBody& b : bodies) {
          if (by_template.count(b.templ)) continue;
          for (const char* n : {"cube", "ps2", "ps1"}) {
            const PolyhedronShape& s = shape(meshes + n + ".obj");
            if (s.vertex_count() == b.point_count) by_template[b.templ] = &s;
          }
        }
      }
      double vertex_error = 0.0;
      auto pairs = frame_pairs(bodies, by_template, vm["max-gap"].as<double>(), seed, motion, vertex_error);
      std::printf(
          "frame %s: %zu bodies, %zu pairs with gap <= %.3g (r_A + r_B); stored vs reconstructed "
          "vertices: max %.2e of 1e-6 (|center| + r)\n",
          path.c_str(), bodies.size(), pairs.size(), vm["max-gap"].as<double>(), vertex_error);
      if (vertex_error > 1.0)
        throw std::runtime_error(path + ": vertices do not match center + R(orientation) * shape vertex");
      // Group by shape pair so the table stays per shape.
      std::map<std::string, std::vector<std::unique_ptr<Pair>>> groups;
      for (auto& p : pairs) {
        std::string key = std::string("f:").append(shape_name(p->a->label()));
        if (p->a != p->b) key.append("-").append(shape_name(p->b->label()));
        groups[key].push_back(std::move(p));
      }
      for (auto& [key, g] : groups) run_set(key, g, reps, overhead, methods, rows);
    }
    print_rows(rows);
  } catch (const std::exception& e) {
    std::cerr << "bench-plane-query: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
