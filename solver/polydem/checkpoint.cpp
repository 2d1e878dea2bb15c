#include "polydem/checkpoint.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <type_traits>

#include <nlohmann/json.hpp>

#include "polydem/atomic_file.hpp"
#include "polydem/error.hpp"

namespace polydem {

namespace {

constexpr char kMagic[8] = {'P', 'D', 'E', 'M', 'C', 'K', 'P', 'T'};
constexpr std::uint32_t kByteOrderMark = 0x01020304u;
constexpr std::size_t kHeaderBytes = 32;

std::uint64_t fnv1a(std::string_view bytes) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const char c : bytes) h = (h ^ static_cast<unsigned char>(c)) * 0x100000001b3ULL;
  return h;
}

// Types copied as their bytes, whole arrays at once: numbers, enums and Eigen's fixed-size vectors and
// quaternions (plain arrays of doubles without padding).
template <class T>
constexpr bool kBlock =
    std::is_arithmetic_v<T> || std::is_enum_v<T> || std::is_same_v<T, Vec3> || std::is_same_v<T, Quat>;
static_assert(sizeof(Vec3) == 3 * sizeof(double) && sizeof(Quat) == 4 * sizeof(double));

// The two directions of one layout: every io() below is called with an Encoder (appends the bytes) or a
// Decoder (reads them back, bounds-checked, into the same fields).
class Encoder {
 public:
  static constexpr bool kReading = false;
  // The layout written: always this binary's.
  static std::uint32_t format() { return kCheckpointFormatVersion; }
  // An empty array's data() may be null, which memcpy and append must not see even for 0 bytes.
  void bytes(void* data, std::size_t n) {
    if (n != 0) out_.append(static_cast<const char*>(data), n);
  }
  std::size_t count(std::size_t n, std::size_t) {
    std::uint64_t v = n;
    bytes(&v, sizeof v);
    return n;
  }
  void section(const char* name) {
    std::string tag(name);
    std::size_t n = count(tag.size(), 1);
    bytes(tag.data(), n);
  }
  std::string take() { return std::move(out_); }

 private:
  std::string out_;
};

class Decoder {
 public:
  static constexpr bool kReading = true;
  Decoder(std::string_view data, const std::string& label, std::uint32_t format)
      : data_(data), label_(label), format_(format) {}
  // The layout being read: this binary's, or an older one it still reads (kOldestReadableFormat).
  std::uint32_t format() const { return format_; }
  void bytes(void* data, std::size_t n) {
    if (n == 0) return;  // data may be null (an empty array)
    if (n > data_.size() - at_) fail("ends early");
    std::memcpy(data, data_.data() + at_, n);
    at_ += n;
  }
  // A count of elements of at least `element_bytes` each: never more than the bytes left can hold, so a
  // damaged count cannot make us allocate gigabytes.
  std::size_t count(std::size_t, std::size_t element_bytes) {
    std::uint64_t v = 0;
    bytes(&v, sizeof v);
    if (element_bytes > 0 && v > (data_.size() - at_) / element_bytes)
      fail("holds a count larger than the file");
    return static_cast<std::size_t>(v);
  }
  void section(const char* name) {
    section_ = name;
    std::string tag;
    tag.resize(count(0, 1));
    bytes(tag.data(), tag.size());
    if (tag != name) fail("has section '" + tag + "' where '" + name + "' belongs");
  }
  bool at_end() const { return at_ == data_.size(); }
  [[noreturn]] void fail(const std::string& what) const {
    std::ostringstream msg;
    msg << label_ << ": malformed checkpoint: the " << section_ << " section " << what << " (at byte "
        << kHeaderBytes + at_ << ")";
    throw InputError(msg.str());
  }

 private:
  std::string_view data_;
  std::size_t at_ = 0;
  std::string label_;
  std::uint32_t format_;
  std::string section_ = "first";
};

// The layout, each structure once: io(ar, x) writes x with an Encoder and reads it with a Decoder. Static
// members of one struct, so that the overloads, which call each other (a vector of wall histories holds
// vectors of springs), all see each other whatever their order.
struct Layout {
  template <class Ar, class T>
  static std::enable_if_t<kBlock<T>> io(Ar& ar, T& v) {
    ar.bytes(&v, sizeof v);
  }

  template <class Ar>
  static void io(Ar& ar, std::string& s) {
    const std::size_t n = ar.count(s.size(), 1);
    if constexpr (Ar::kReading) s.resize(n);
    ar.bytes(s.data(), n);
  }

  template <class Ar>
  static void io(Ar& ar, bool& b) {
    std::uint8_t v = b ? 1 : 0;
    ar.bytes(&v, 1);
    b = v != 0;
  }

  template <class Ar, class A, class B>
  static void io(Ar& ar, std::pair<A, B>& p) {
    io(ar, p.first), io(ar, p.second);
  }

  // A vector: its count, then its elements (block types in one copy, with their size so that a change of an
  // element type is caught rather than misread).
  template <class Ar, class T>
  static void io(Ar& ar, std::vector<T>& v) {
    if constexpr (kBlock<T>) {
      std::uint32_t element = sizeof(T);
      ar.bytes(&element, sizeof element);
      if constexpr (Ar::kReading) {
        if (element != sizeof(T))
          ar.fail("holds elements of " + std::to_string(element) + " bytes where this binary has " +
                  std::to_string(sizeof(T)));
      }
      const std::size_t n = ar.count(v.size(), sizeof(T));
      if constexpr (Ar::kReading) v.resize(n);
      ar.bytes(v.data(), n * sizeof(T));
    } else {
      // Every element type here takes at least 8 bytes (a count, or a number).
      const std::size_t n = ar.count(v.size(), 8);
      if constexpr (Ar::kReading) v.resize(n);
      for (T& e : v) io(ar, e);
    }
  }

  template <class Ar, class T, std::size_t N>
  static void io(Ar& ar, std::array<T, N>& a) {
    for (T& e : a) io(ar, e);
  }

  template <class Ar>
  static void io(Ar& ar, PointSpring& s) {
    io(ar, s.key), io(ar, s.spring);
  }

  template <class Ar>
  static void io(Ar& ar, CommonPlaneWarmStart& w) {
    io(ar, w.normal), io(ar, w.gap), io(ar, w.vertex_a), io(ar, w.vertex_b), io(ar, w.feature);
    io(ar, w.index_a), io(ar, w.index_b);
  }

  template <class Ar>
  static void io(Ar& ar, PolyhedronHistory& h) {
    io(ar, h.plane.warm), io(ar, h.plane.valid), io(ar, h.springs);
  }

  template <class Ar>
  static void io(Ar& ar, WallPlane& p) {
    io(ar, p.key), io(ar, p.warm);
  }

  template <class Ar>
  static void io(Ar& ar, WallHistory& h) {
    io(ar, h.springs), io(ar, h.planes);
  }

  template <class Ar, class History>
  static void io(Ar& ar, PairList<History>& list) {
    io(ar, list.a), io(ar, list.b), io(ar, list.history);
  }

  template <class Ar>
  static void io(Ar& ar, ContactWork& w) {
    io(ar, w.candidates), io(ar, w.plane_queries), io(ar, w.touching), io(ar, w.contact_points);
  }

  template <class Ar>
  static void io(Ar& ar, BedRecord& b) {
    io(ar, b.taken), io(ar, b.time), io(ar, b.bodies), io(ar, b.bodies_waiting), io(ar, b.height);
    io(ar, b.top), io(ar, b.kinetic_energy), io(ar, b.max_speed), io(ar, b.settled);
  }

  template <class Ar>
  static void io(Ar& ar, PositionSnapshot& s) {
    io(ar, s.time), io(ar, s.ids), io(ar, s.positions);
  }

  template <class Ar>
  static void io(Ar& ar, FrameTiming& f) {
    io(ar, f.time), io(ar, f.wall_seconds), io(ar, f.cpu_seconds), io(ar, f.steps), io(ar, f.body_steps);
    io(ar, f.bodies);
  }

  // The stage profile is timings only (not state): its bytes, so a stage added to it needs no edit here.
  template <class Ar>
  static void io(Ar& ar, StageProfile& p) {
    static_assert(std::is_trivially_copyable_v<StageProfile>);
    std::uint32_t size = sizeof p;
    ar.bytes(&size, sizeof size);
    if constexpr (Ar::kReading) {
      if (size != sizeof p) ar.fail("holds a stage profile of " + std::to_string(size) + " bytes");
    }
    ar.bytes(&p, sizeof p);
  }

  template <class Ar>
  static void io(Ar& ar, CheckpointOrigin& o) {
    ar.section("origin");
    io(ar, o.polydem_version), io(ar, o.git_commit), io(ar, o.binary_hash), io(ar, o.scene_hash);
    io(ar, o.scene_file), io(ar, o.overrides);
  }

  template <class Ar>
  static void io(Ar& ar, World& w) {
    ar.section("world");
    io(ar, w.time), io(ar, w.step);
    // Every per-body array, through the registry: an array added there is carried without an edit here.
    std::uint32_t arrays = 0;
    w.for_each_body_array([&](auto&, auto) { ++arrays; });
    std::uint32_t written = arrays;
    ar.bytes(&written, sizeof written);
    if constexpr (Ar::kReading) {
      if (written != arrays)
        ar.fail("holds " + std::to_string(written) + " per-body arrays where this binary has " +
                std::to_string(arrays));
    }
    w.for_each_body_array([&](auto& array, auto) { io(ar, array); });
    io(ar, w.wall_offset), io(ar, w.wall_velocity);
    io(ar, w.initial_mass_ng), io(ar, w.discharged_mass_ng), io(ar, w.discharged_count),
        io(ar, w.removed_count);
    std::uint64_t next_insertion = w.next_insertion;
    io(ar, next_insertion);
    w.next_insertion = static_cast<std::size_t>(next_insertion);
    io(ar, w.next_id);
    ar.section("contacts");
    w.contacts.for_each_pair_list([&](PairKind, auto& list) { io(ar, list); });
    io(ar, w.contacts.wall);
  }

  template <class Ar>
  static void io(Ar& ar, RunBookkeeping& r) {
    ar.section("run");
    io(ar, r.frame_times), io(ar, r.last_frame_step), io(ar, r.mass_rows), io(ar, r.mass_last_step);
    io(ar, r.steps), io(ar, r.body_steps), io(ar, r.wall_seconds), io(ar, r.cpu_seconds);
    io(ar, r.last_discharge_time), io(ar, r.discharged_so_far), io(ar, r.idle_energy), io(ar, r.bed);
    io(ar, r.timeline), io(ar, r.started_at_utc), io(ar, r.resumes);
    io(ar, r.position_snapshots), io(ar, r.next_snapshot_time);
    // Format 3 ends here, without the branch record: a branch written in it (branches came a little
    // before format 4) is read as a run that is not one.
    if (ar.format() >= 4) io(ar, r.branched_from);
  }

  template <class Ar>
  static void io(Ar& ar, Checkpoint& c) {
    io(ar, c.origin);
    io(ar, c.world);
    ar.section("solver");
    io(ar, c.basis.position), io(ar, c.basis.orientation), io(ar, c.basis.wall_offset);
    io(ar, c.work), io(ar, c.profile);
    io(ar, c.run);
  }
};

template <class T>
void put_header_field(std::string& out, T v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof v);
}

}  // namespace

void NeighbourTracker::observe(const Solver& solver) {
  if (solver.profile().neighbour_rebuilds == seen_) return;
  seen_ = solver.profile().neighbour_rebuilds;
  const World& w = solver.world();
  basis_.position = w.position;
  basis_.orientation = w.orientation;
  basis_.wall_offset = w.wall_offset;
}

void NeighbourTracker::reset(const Solver& solver, Solver::NeighbourBasis basis) {
  seen_ = solver.profile().neighbour_rebuilds;
  basis_ = std::move(basis);
}

std::string encode_checkpoint(const CheckpointOrigin& origin, const Solver& solver,
                              const Solver::NeighbourBasis& basis, const RunBookkeeping& run) {
  // The layout is described once, on a Checkpoint; encoding copies the state into one (a few MB at most,
  // written every few minutes).
  Checkpoint c;
  c.origin = origin;
  c.world = solver.world();
  c.basis = basis;
  c.work = solver.work_counters();
  c.profile = solver.profile();
  c.run = run;
  Encoder enc;
  Layout::io(enc, c);
  const std::string payload = enc.take();
  std::string out(kMagic, sizeof kMagic);
  put_header_field(out, kCheckpointFormatVersion);
  put_header_field(out, kByteOrderMark);
  put_header_field(out, static_cast<std::uint64_t>(payload.size()));
  put_header_field(out, fnv1a(payload));
  out += payload;
  return out;
}

Checkpoint decode_checkpoint(std::string_view bytes, const std::string& label) {
  auto fail = [&](const std::string& what) { throw InputError(label + ": " + what); };
  if (bytes.size() < sizeof kMagic || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    fail("not a polydem checkpoint (it does not start with PDEMCKPT)");
  if (bytes.size() < kHeaderBytes)
    fail("truncated checkpoint: " + std::to_string(bytes.size()) + " bytes, shorter than its " +
         std::to_string(kHeaderBytes) + "-byte header");
  std::uint32_t version = 0, mark = 0;
  std::uint64_t length = 0, checksum = 0;
  std::memcpy(&version, bytes.data() + 8, 4);
  std::memcpy(&mark, bytes.data() + 12, 4);
  std::memcpy(&length, bytes.data() + 16, 8);
  std::memcpy(&checksum, bytes.data() + 24, 8);
  if (mark != kByteOrderMark) fail("checkpoint written on a machine of the other byte order");
  if (version < kOldestReadableFormat || version > kCheckpointFormatVersion)
    fail("checkpoint format version " + std::to_string(version) + "; this binary reads versions " +
         std::to_string(kOldestReadableFormat) + " to " + std::to_string(kCheckpointFormatVersion));
  const std::string_view payload = bytes.substr(kHeaderBytes);
  if (payload.size() < length)
    fail("truncated checkpoint: " + std::to_string(bytes.size()) + " bytes, its header says " +
         std::to_string(kHeaderBytes + length));
  if (payload.size() > length)
    fail("damaged checkpoint: " + std::to_string(bytes.size() - kHeaderBytes - length) +
         " bytes after the end its header gives");
  if (fnv1a(payload) != checksum)
    fail("corrupt checkpoint: the checksum of its contents is " + hash_hex(fnv1a(payload)) +
         ", its header says " + hash_hex(checksum));
  Decoder dec(payload, label, version);
  Checkpoint c;
  Layout::io(dec, c);
  if (!dec.at_end()) dec.fail("is followed by bytes that belong to no section");
  return c;
}

void reseal_checkpoint(std::string& bytes) {
  if (bytes.size() < kHeaderBytes) return;
  const std::string_view payload = std::string_view(bytes).substr(kHeaderBytes);
  const std::uint64_t length = payload.size(), checksum = fnv1a(payload);
  std::memcpy(bytes.data() + 16, &length, sizeof length);
  std::memcpy(bytes.data() + 24, &checksum, sizeof checksum);
}

Checkpoint read_checkpoint(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string() + ": cannot open the checkpoint: " + std::strerror(errno));
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return decode_checkpoint(bytes.str(), file.string());
}

void write_checkpoint(const std::filesystem::path& file, const std::string& bytes) {
  write_text_atomically(file, bytes);
}

CheckpointOrigin current_origin(const Scene& scene, const std::string& scene_file,
                                const std::vector<std::string>& overrides) {
  CheckpointOrigin o;
  o.polydem_version = polydem_version();
  o.git_commit = git_commit();
  o.binary_hash = binary_hash();
  o.scene_hash = scene.input_hash;
  o.scene_file = scene_file;
  o.overrides = overrides;
  return o;
}

void check_checkpoint(const Checkpoint& c, const CheckpointOrigin& current, const Scene& scene,
                      const std::string& label) {
  const CheckpointOrigin& o = c.origin;
  if (o.polydem_version != current.polydem_version || o.git_commit != current.git_commit ||
      o.binary_hash != current.binary_hash)
    throw InputError(label + ": the checkpoint was written by another binary (polydem " + o.polydem_version +
                     ", git " + o.git_commit + ", binary hash " + o.binary_hash + "; this is polydem " +
                     current.polydem_version + ", git " + current.git_commit + ", binary hash " +
                     current.binary_hash +
                     "): a run resumes bitwise only in the binary that wrote it; start it again");
  if (o.scene_hash != current.scene_hash)
    throw InputError(label + ": the checkpoint was written for another scene (input hash " +
                     hash_hex(o.scene_hash) + ", this scene's is " + hash_hex(current.scene_hash) +
                     "): the scene file, an override or a shape or mesh file differs");
  check_checkpoint_state(c, scene, label);
}

namespace {

bool finite(const double& x) {
  return std::isfinite(x);
}
bool finite(const Vec3& v) {
  return v.allFinite();
}
bool finite(const Quat& q) {
  return q.coeffs().allFinite();
}
template <class T>
bool finite(const T&) {
  return true;
}

}  // namespace

void check_checkpoint_state(const Checkpoint& c, const Scene& scene, const std::string& label) {
  auto bad = [&](const std::string& what) {
    throw InputError(label + ": the checkpoint does not fit the scene: " + what);
  };
  // Poses are rotations: a quaternion far from unit length (an edited file) would scale the bodies and
  // overflow their vertices.
  auto rotation = [](const Quat& q) { return std::abs(q.norm() - 1.0) <= 1e-6; };
  World& w = const_cast<World&>(c.world);  // the registry walk has no const form; nothing is changed
  const std::size_t n = w.body_count();
  // Every number finite (a run stops at the first that is not), every body within reach of the walls.
  w.for_each_body_array([&](auto& array, auto) {
    if (array.size() != n) bad("per-body arrays of different lengths");
    for (const auto& v : array) {
      if (!finite(v)) bad("a number that is not finite in the body state");
    }
  });
  if (!std::isfinite(w.time) || w.step < 0) bad("time " + std::to_string(w.time));
  // A branch's record is JSON text that run.json takes over as it is.
  if (!c.run.branched_from.empty() && !nlohmann::json::accept(c.run.branched_from))
    bad("its branch record (branched_from) is not JSON");
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const Wall& wall : scene.walls) {
    for (const Vec3& v : wall.vertices) {
      lo = lo.cwiseMin(v).cwiseMin(v + wall.motion.displacement);
      hi = hi.cwiseMax(v).cwiseMax(v + wall.motion.displacement);
    }
  }
  const double reach = lo.allFinite() ? 100.0 * (hi - lo).norm() + 1.0 : 1e6;
  if (!lo.allFinite()) lo = hi = Vec3::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const int t = w.template_index[i];
    if (t < 0 || static_cast<std::size_t>(t) >= scene.templates.size())
      bad("body " + std::to_string(i) + " has template " + std::to_string(t));
    const ShapeTemplate& shape = scene.templates[t];
    if (w.kind[i] != shape.kind || w.radius[i] != shape.bounding_radius || w.mass[i] != shape.mass ||
        w.inv_mass[i] != 1.0 / shape.mass || w.inv_inertia[i] != shape.principal_inertia.cwiseInverse() ||
        w.rotates[i] != (shape.rotation_free ? 0 : 1))
      bad("body " + std::to_string(i) + " is not made as its template " + shape.name);
    if (i > 0 && w.id[i] <= w.id[i - 1]) bad("body ids out of order");
    if (w.id[i] < 0 || w.id[i] >= w.next_id) bad("body id " + std::to_string(w.id[i]));
    if (!rotation(w.orientation[i]))
      bad("body " + std::to_string(i) + " has an orientation that is not a unit quaternion");
    if ((w.position[i].array() < lo.array() - reach).any() ||
        (w.position[i].array() > hi.array() + reach).any())
      bad("body " + std::to_string(i) + " is " + std::to_string(reach) + " m beyond the walls");
    // The next drift must not carry it further than that either (a step's runaway check comes after it).
    if ((w.velocity[i].norm() + w.force[i].norm() * w.inv_mass[i] * scene.time_step) * scene.time_step >
        reach)
      bad("body " + std::to_string(i) + " moves " + std::to_string(reach) + " m in one step");
    // Nor turn it absurdly: the free rotation's half-turn tangents must stay far from overflowing (an
    // edited angular momentum of 1e200 made the next orientation NaN).
    if (w.rotates[i]) {
      const Vec3 momentum = w.angular_momentum[i] + w.torque[i] * (0.5 * scene.time_step);
      const Vec3 spin = w.inv_inertia[i].cwiseProduct(w.orientation[i].conjugate() * momentum);
      if (!(spin.norm() * scene.time_step <= 1e3))
        bad("body " + std::to_string(i) + " turns more than 1000 rad in one step");
    }
  }
  if (w.wall_offset.size() != scene.walls.size() || w.wall_velocity.size() != scene.walls.size())
    bad(std::to_string(w.wall_offset.size()) + " wall poses for " + std::to_string(scene.walls.size()) +
        " walls");
  for (std::size_t k = 0; k < w.wall_offset.size(); ++k) {
    if (!w.wall_offset[k].allFinite() || !w.wall_velocity[k].allFinite() || w.wall_offset[k].norm() > reach)
      bad("the pose of wall " + std::to_string(k));
  }
  if (w.next_insertion > scene.insertions.size()) bad("pour batch " + std::to_string(w.next_insertion));
  if (w.initial_mass_ng < 0 || w.discharged_mass_ng < 0 || w.discharged_mass_ng > w.initial_mass_ng ||
      w.discharged_count < 0 || w.removed_count < 0 || w.removed_count > w.discharged_count)
    bad("a mass ledger that does not add up");
  auto springs_finite = [&](const PointSprings& springs) {
    for (const PointSpring& s : springs) {
      if (!s.spring.allFinite()) bad("a spring that is not finite");
    }
  };
  auto plane_fits = [&](const CommonPlaneWarmStart& p) {
    const int feature = static_cast<int>(p.feature);
    if (feature < 0 || feature > static_cast<int>(CommonPlaneFeature::kVertexOfAEdgeOfB))
      bad("a common plane with feature " + std::to_string(feature));
    if (!p.normal.allFinite() || !std::isfinite(p.gap)) bad("a common plane that is not finite");
  };
  w.contacts.for_each_pair_list([&](PairKind kind, const auto& list) {
    if (list.b.size() != list.a.size() || list.history.size() != list.a.size())
      bad("a pair list of mixed lengths");
    for (std::size_t p = 0; p < list.size(); ++p) {
      const std::uint32_t a = list.a[p], b = list.b[p];
      if (a >= b || b >= n) bad("pair (" + std::to_string(a) + ", " + std::to_string(b) + ")");
      if (p > 0 && std::make_pair(list.a[p - 1], list.b[p - 1]) >= std::make_pair(a, b))
        bad("pairs out of order");
      if (pair_kind(w.kind[a], w.kind[b]) != kind) bad("a pair in the list of another kind");
      const auto& h = list.history[p];
      using History = std::decay_t<decltype(h)>;
      if constexpr (std::is_same_v<History, Vec3>) {
        if (!h.allFinite()) bad("a spring that is not finite");
      } else if constexpr (std::is_same_v<History, PolyhedronHistory>) {
        plane_fits(h.plane.warm);
        springs_finite(h.springs);
      } else {
        springs_finite(h);
      }
    }
  });
  if (w.contacts.wall.size() != n)
    bad("wall histories for " + std::to_string(w.contacts.wall.size()) + " bodies");
  for (const WallHistory& h : w.contacts.wall) {
    springs_finite(h.springs);
    for (const WallPlane& p : h.planes) {
      const std::uint64_t wall = p.key >> 32, triangle = p.key & 0xffffffffu;
      if (wall >= scene.walls.size() || triangle >= scene.walls[wall].triangles.size())
        bad("a prism plane of wall " + std::to_string(wall) + " triangle " + std::to_string(triangle));
      plane_fits(p.warm);
    }
  }
  const Solver::NeighbourBasis& basis = c.basis;
  if (basis.position.size() != n || basis.orientation.size() != n ||
      basis.wall_offset.size() != scene.walls.size())
    bad("the neighbour basis has " + std::to_string(basis.position.size()) + " bodies");
  // Written so that a NaN fails every test (a NaN basis position passed "farther than reach").
  for (std::size_t i = 0; i < n; ++i) {
    if (!basis.orientation[i].coeffs().allFinite() || !rotation(basis.orientation[i]) ||
        !basis.position[i].allFinite() || !((basis.position[i] - w.position[i]).norm() <= reach))
      bad("the neighbour basis of body " + std::to_string(i));
  }
  for (std::size_t k = 0; k < basis.wall_offset.size(); ++k) {
    if (!basis.wall_offset[k].allFinite() || !((basis.wall_offset[k] - w.wall_offset[k]).norm() <= reach))
      bad("the neighbour basis of wall " + std::to_string(k));
  }
  const RunBookkeeping& r = c.run;
  if (r.last_frame_step > w.step || r.mass_last_step > w.step || r.steps > w.step)
    bad("bookkeeping past the step of the state");
  for (std::size_t k = 0; k < r.position_snapshots.size(); ++k) {
    const PositionSnapshot& snap = r.position_snapshots[k];
    const bool ascending = std::adjacent_find(snap.ids.begin(), snap.ids.end(),
                                              [](BodyId x, BodyId y) { return !(x < y); }) == snap.ids.end();
    if (snap.ids.size() != snap.positions.size() || !ascending || !(snap.time <= w.time) ||
        (k > 0 && !(r.position_snapshots[k - 1].time < snap.time)))
      bad("the flow stop's position snapshot " + std::to_string(k));
  }
  // The run catches the snapshot clock up one period at a time from here: it must not lie before the
  // first snapshot's time (nor be a NaN), or that would never end.
  const double first_snapshot = scene.probe.gate_open_end + scene.stop.margin - scene.stop.idle_time;
  if (!std::isfinite(r.next_snapshot_time) || !(r.next_snapshot_time >= first_snapshot - scene.time_step))
    bad("the flow stop's next snapshot time (" + std::to_string(r.next_snapshot_time) + " s)");
}

void restore_checkpoint(Solver& solver, Checkpoint& c, NeighbourTracker& tracker) {
  solver.restore(std::move(c.world), c.basis, c.work);
  solver.profile() = c.profile;
  tracker.reset(solver, std::move(c.basis));
}

}  // namespace polydem
