#include "polydem/scene_loader.hpp"

#include <boost/program_options.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <sstream>

#include "polydem/cluster_shape.hpp"
#include "polydem/error.hpp"
#include "polydem/fill.hpp"
#include "polydem/hopper_geometry.hpp"
#include "polydem/shipped_data.hpp"

namespace polydem {

namespace po = boost::program_options;

namespace {

using KeyType = SceneValueType;

struct KeySpec {
  SceneKey key;
  KeyType type;
  double min = -std::numeric_limits<double>::infinity();  // valid range for numbers
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false;  // min itself excluded
  // May differ between a run and a branch of it (polydem-solve --branch, branch.hpp): a key that only
  // changes what happens from now on, never the state a checkpoint holds or how it was reached.
  bool branchable = false;
};

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr bool kBranchable = true;

const std::vector<KeySpec>& key_specs() {
  static const std::vector<KeySpec> specs = {
      {{"scene.units", "SI", "", "unit system of every value in the file; must be SI"}, KeyType::kText},
      {{"scene.description", "", "", "free text, echoed in run.json"}, KeyType::kText},
      {{"time.dt", "1e-5", "s",
        "time step, > 0, or auto (at most the shortest contact duration / 50, dividing "
        "output.mass_interval)"},
       KeyType::kReal,
       0,
       1,
       true},
      {{"time.end_time", "4.0", "s", "simulated time at which the run stops, > 0"},
       KeyType::kReal,
       0,
       kInf,
       true,
       kBranchable},
      {{"time.allow_coarse_step", "false", "", "accept fewer than 20 steps per contact duration"},
       KeyType::kBool},
      {{"world.gravity", "0 0 -9.81", "m/s^2", "gravity vector, three numbers"}, KeyType::kVector},
      {{"world.sleep", "off", "",
        "resting bodies sleep: not integrated, their contacts with sleeping bodies and walls not evaluated "
        "until a fast body or a moving wall comes within reach"},
       KeyType::kBool,
       -kInf,
       kInf,
       false,
       kBranchable},
      {{"world.sleep_speed", "5e-3", "m/s",
        "a body is slow below this speed (of its centre, and angular speed x bounding radius), > 0"},
       KeyType::kReal,
       0,
       kInf,
       true,
       kBranchable},
      {{"world.sleep_time", "0.1", "s",
        "how long a body must stay slow, with no fast body within the skin, before it sleeps, > 0"},
       KeyType::kReal,
       0,
       kInf,
       true,
       kBranchable},
      {{"hopper.design", "1", "-", "design number 1-6 of Hoehner et al. (2012), a label only"},
       KeyType::kInteger,
       1,
       6},
      {{"hopper.width", "0.4", "m", "box width W (x), > 0"}, KeyType::kReal, 0, kInf, true},
      {{"hopper.depth", "0.2", "m", "box depth D (y), > 0"}, KeyType::kReal, 0, kInf, true},
      {{"hopper.height", "1.0", "m", "height H of the vertical box walls above the hopper section, > 0"},
       KeyType::kReal,
       0,
       kInf,
       true},
      {{"hopper.hopper_angle_deg", "0", "deg",
        "hopper wall angle from the horizontal, 0 (flat bottom) to 80"},
       KeyType::kReal,
       0,
       80},
      {{"hopper.orifice_width", "0.15", "m", "orifice side in x, > 0 and < hopper.width"},
       KeyType::kReal,
       0,
       kInf,
       true},
      {{"hopper.orifice_depth", "0.15", "m", "orifice side in y, > 0 and < hopper.depth"},
       KeyType::kReal,
       0,
       kInf,
       true},
      {{"hopper.orifice_side", "", "m",
        "side of a square orifice, > 0: sets orifice_width and orifice_depth together (give neither of them "
        "then); empty: those two keys apply"},
       KeyType::kReal,
       0,
       kInf,
       true},
      {{"hopper.gate_open_start", "1.0", "s", "time the gate starts to slide open, >= 0"},
       KeyType::kReal,
       0,
       kInf},
      {{"hopper.gate_open_end", "1.2", "s", "time the orifice is fully open, > gate_open_start"},
       KeyType::kReal,
       0,
       kInf},
      {{"hopper.gate_gap", "5e-4", "m", "gate plate distance below the orifice plane, >= 0"},
       KeyType::kReal,
       0,
       kInf},
      {{"hopper.gate_margin", "0.01", "m", "gate overlap beyond the orifice on each side, >= 0"},
       KeyType::kReal,
       0,
       kInf},
      {{"particles.shape", "sphere", "",
        "sphere, cls1, cls2, cls3 (clusters of 30/20/10 sub-spheres, meshes/clsN.clu), ps1, ps2, ps3 "
        "(polyhedra of 112/24/12 triangles, meshes/ps1.obj, ps2.obj, cube.obj), cluster or polyhedron (file "
        "in particles.shape_file)"},
       KeyType::kText},
      {{"particles.shape_file", "", "",
        "template for shape = cluster (.clu) or polyhedron (closed convex .obj or .stl mesh, m), relative "
        "to the scene file"},
       KeyType::kText},
      {{"particles.sizing", "inscribed", "",
        "polyhedra: inscribed (the mesh as it is; the committed meshes have their vertices on the d = 25 mm "
        "sphere, reading A) or circumscribed (scaled so the nearest face plane is at the mesh's bounding "
        "radius: the sphere inscribed in the polyhedron, reading B; the cube then has edge d)"},
       KeyType::kText},
      {{"particles.mesh_dir", "../meshes", "",
        "where the named shapes (cls1, ...) live, relative to the scene file; left at its default, a "
        "directory without the shape's file is followed by the installed meshes (share/polydem/meshes "
        "beside the binary, then the install prefix's) and the source tree's meshes/"},
       KeyType::kText},
      {{"particles.shape_scale", "1.0", "-",
        "factor applied to template coordinates (clusters, polyhedra), > 0"},
       KeyType::kReal,
       0,
       kInf,
       true},
      {{"particles.diameter", "0.025", "m", "sphere diameter d, > 0 (templates carry their own size)"},
       KeyType::kReal,
       0,
       kInf,
       true},
      {{"particles.multi_contact", "mean", "",
        "mean (Hoehner et al. eqs. 3-4, 7-8) or sum of the forces of a body pair's contact points (clusters, "
        "polyhedra)"},
       KeyType::kText},
      {{"polyhedra.common_plane", "fcp", "",
        "common-plane search: fcp (Fast Common Plane of Nezami et al. with the separation loop) or cundall "
        "(Cundall's iterative rotation)"},
       KeyType::kText},
      {{"polyhedra.contact_points", "2", "",
        "contact points: 2 (vertices inside the other body plus edge crossings, Hoehner's approach #2) or 1 "
        "(every vertex beyond the plane, approach #1)"},
       KeyType::kText},
      {{"polyhedra.separation_growth", "1.5", "-",
        "kappa > 1: factor by which FCP grows the temporary separation of overlapping bodies"},
       KeyType::kReal,
       1,
       100,
       true},
      {{"polyhedra.wall_prism_depth", "auto", "m",
        "depth of the prism behind each wall triangle that polyhedra meet; auto: half the polyhedron's "
        "bounding radius"},
       KeyType::kText},
      {{"particles.density", "950", "kg/m^3", "solid density, > 0"}, KeyType::kReal, 0, kInf, true},
      {{"particles.stiffness", "1e5", "N/m", "linear normal stiffness k_n particle-particle, > 0"},
       KeyType::kReal,
       0,
       kInf,
       true},
      {{"particles.restitution", "0.7", "-", "normal restitution particle-particle, in (0, 1]"},
       KeyType::kReal,
       0,
       1,
       true},
      {{"particles.tangential_stiffness_ratio", "0.2857142857142857", "-",
        "k_t / k_n particle-particle, >= 0 (2/7 by default)"},
       KeyType::kReal,
       0,
       kInf},
      {{"particles.friction", "0.3", "-", "Coulomb friction particle-particle, 0 to 10"},
       KeyType::kReal,
       0,
       10},
      {{"particles.contact_law", "linear", "",
        "normal and tangential law particle-particle: linear (spring-dashpot with Cundall-Strack friction, "
        "the paper's) or "
        "hertz (Hertz-Mindlin with Tsuji damping, as LIGGGHTS' model hertz; stiffness keys then unused)"},
       KeyType::kText},
      {{"particles.youngs_modulus", "1e7", "Pa",
        "Young's modulus E for the hertz law particle-particle, > 0"},
       KeyType::kReal,
       0,
       kInf,
       true},
      {{"particles.poisson_ratio", "0.3", "-",
        "Poisson's ratio nu for the hertz law particle-particle, in (-1, 0.5]"},
       KeyType::kReal,
       -1,
       0.5,
       true},
      {{"walls.stiffness", "1e5", "N/m", "linear normal stiffness k_n particle-wall, > 0"},
       KeyType::kReal,
       0,
       kInf,
       true},
      {{"walls.restitution", "0.7", "-", "normal restitution particle-wall, in (0, 1]"},
       KeyType::kReal,
       0,
       1,
       true},
      {{"walls.tangential_stiffness_ratio", "0.2857142857142857", "-", "k_t / k_n particle-wall, >= 0"},
       KeyType::kReal,
       0,
       kInf},
      {{"walls.friction", "0.3", "-", "Coulomb friction particle-wall, 0 to 10"}, KeyType::kReal, 0, 10},
      {{"walls.contact_law", "linear", "",
        "normal and tangential law particle-wall: linear (spring-dashpot with Cundall-Strack friction, the "
        "paper's) or "
        "hertz (Hertz-Mindlin with Tsuji damping, as LIGGGHTS' model hertz; stiffness keys then unused)"},
       KeyType::kText},
      {{"walls.youngs_modulus", "1e7", "Pa", "Young's modulus E for the hertz law particle-wall, > 0"},
       KeyType::kReal,
       0,
       kInf,
       true},
      {{"walls.poisson_ratio", "0.3", "-",
        "Poisson's ratio nu for the hertz law particle-wall, in (-1, 0.5]"},
       KeyType::kReal,
       -1,
       0.5,
       true},
      {{"walls.meshes", "", "",
        "extra static wall meshes (STL or OBJ), space-separated, relative to the scene file"},
       KeyType::kText},
      {{"walls.mesh_scale", "1.0", "-", "factor applied to extra mesh coordinates to get metres, > 0"},
       KeyType::kReal,
       0,
       kInf,
       true},
      {{"fill.mass", "15.0", "kg", "mass of the fill; body count = round(mass / body mass), > 0"},
       KeyType::kReal,
       0,
       kInf,
       true},
      {{"fill.seed", "1", "-", "seed of the lattice jitter, >= 0"},
       KeyType::kInteger,
       0,
       9.007199254740992e15},
      {{"fill.lattice", "fcc", "", "fcc (face-centred cubic) or cubic lattice of the initial sites"},
       KeyType::kText},
      {{"fill.spacing_factor", "1.1", "-", "nearest-neighbour lattice spacing / bounding diameter, > 1"},
       KeyType::kReal,
       1,
       10,
       true},
      {{"fill.jitter", "0.8", "-", "random shift as a fraction of the free lattice gap, 0 to 0.99"},
       KeyType::kReal,
       0,
       0.99},
      {{"fill.clearance", "1e-3", "m",
        "minimum body-wall distance at t = 0 (and body-bed gap of a pour), >= 0"},
       KeyType::kReal,
       0,
       kInf},
      {{"fill.pour", "auto", "",
        "auto: bodies the lattice cannot hold are poured into the top of the hopper in batches as the bed "
        "settles (all before hopper.gate_open_start); off: that is an error"},
       KeyType::kText},
      {{"fill.pour_height", "0.3", "m",
        "height of the pour's insertion region at the top of the lattice (at most its upper half), > 0"},
       KeyType::kReal,
       0,
       kInf,
       true},
      {{"neighbour.skin", "2.5e-3", "m", "Verlet skin added to the contact search radius, > 0"},
       KeyType::kReal,
       0,
       kInf,
       true},
      {{"sink.depth", "0.1", "m",
        "bodies this far below the orifice plane leave the simulation, > body radius + gate gap"},
       KeyType::kReal,
       0,
       kInf,
       true},
      {{"stop.enabled", "false", "",
        "end the run before time.end_time once the hopper is empty or the flow has stopped (stop.idle_time, "
        "stop.kinetic_energy and stop.max_speed all met), never before hopper.gate_open_end + stop.margin"},
       KeyType::kBool,
       -kInf,
       kInf,
       false,
       kBranchable},
      {{"stop.idle_time", "1.0", "s",
        "the flow has stopped when no body has been discharged for this long, > 0"},
       KeyType::kReal,
       0,
       kInf,
       true},
      {{"stop.kinetic_energy", "1e-6", "J/kg",
        "... and the kinetic energy of all bodies per kg of mass in the hopper is at most this, >= 0"},
       KeyType::kReal,
       0,
       kInf,
       false,
       kBranchable},
      {{"stop.max_speed", "1e-3", "m/s",
        "... and no body in the hopper has moved faster than this on average over the last stop.idle_time "
        "(distance from a position snapshot over the time since; snapshots are taken every idle_time / 4, so "
        "the one used is 1 to 1.25 idle_time old), >= 0"},
       KeyType::kReal,
       0,
       kInf,
       false,
       kBranchable},
      {{"stop.margin", "0.5", "s", "the earliest stop is this long after hopper.gate_open_end, >= 0"},
       KeyType::kReal,
       0,
       kInf},
      {{"output.frame_interval", "0.05", "s", "time between VTU frames, >= time.dt"},
       KeyType::kReal,
       0,
       kInf,
       true},
      {{"output.mass_interval", "1e-3", "s", "time between mass.csv rows, >= time.dt"},
       KeyType::kReal,
       0,
       kInf,
       true},
      {{"output.checkpoint_interval", "300", "s",
        "wall-clock (not simulated) time between checkpoints (checkpoint.bin, for polydem-solve --resume), "
        ">= 0; 0: none at intervals (SIGINT and SIGTERM still write one)"},
       KeyType::kReal,
       0,
       kInf,
       false,
       kBranchable},
  };
  return specs;
}

const KeySpec* find_spec(const std::string& name) {
  for (const KeySpec& s : key_specs()) {
    if (s.key.name == name) return &s;
  }
  return nullptr;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

// Where each key's value came from.
struct Origin {
  std::string file;
  int line = 0;  // 0: default or override
  bool override = false;
  std::string dir;  // directory that relative paths in the value resolve against
};

class Values {
 public:
  Values(std::string label) : label_(std::move(label)) {}

  void set(const std::string& key, const std::string& value, Origin origin) {
    values_[key] = value;
    origins_[key] = std::move(origin);
    order_[key] = ++sets_;
  }
  // Of two keys, the one whose value was set later (file layers in reading order, then --set).
  const std::string& later(const std::string& a, const std::string& b) const {
    return order_.at(a) >= order_.at(b) ? a : b;
  }
  std::string where(const std::string& key) const {
    auto it = origins_.find(key);
    if (it == origins_.end()) return input_location(label_, 0, key);
    if (it->second.override) return "--set " + key;
    return input_location(it->second.file, it->second.line, key);
  }
  [[noreturn]] void fail(const std::string& key, const std::string& message) const {
    throw InputError(where(key) + ": " + message);
  }
  const std::string& raw(const std::string& key) const { return values_.at(key); }
  // True when no file and no --set wrote the key.
  bool is_default(const std::string& key) const {
    const Origin& o = origins_.at(key);
    return o.line == 0 && !o.override;
  }
  // A path written as the value of `key`, resolved against the directory of the file that wrote it.
  std::filesystem::path path(const std::string& key, const std::filesystem::path& value) const {
    if (value.empty() || value.is_absolute()) return value;
    return std::filesystem::path(origins_.at(key).dir) / value;
  }

  double real(const std::string& key) const {
    const KeySpec& spec = *find_spec(key);
    const std::string& text = raw(key);
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(v))
      fail(key, "expected a number" + unit_phrase(spec) + ", got '" + text + "'");
    check_range(spec, v);
    return v;
  }
  long long integer(const std::string& key) const {
    const KeySpec& spec = *find_spec(key);
    const std::string& text = raw(key);
    char* end = nullptr;
    errno = 0;
    const long long v = std::strtoll(text.c_str(), &end, 10);
    if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE)
      fail(key, "expected an integer, got '" + text + "'");
    check_range(spec, static_cast<double>(v));
    return v;
  }
  bool boolean(const std::string& key) const {
    std::string t = raw(key);
    std::transform(t.begin(), t.end(), t.begin(), [](unsigned char c) { return std::tolower(c); });
    if (t == "true" || t == "yes" || t == "on" || t == "1") return true;
    if (t == "false" || t == "no" || t == "off" || t == "0") return false;
    fail(key, "expected true or false, got '" + raw(key) + "'");
  }
  Vec3 vector(const std::string& key) const {
    std::istringstream in(raw(key));
    Vec3 v;
    std::string extra;
    if (!(in >> v.x() >> v.y() >> v.z()) || (in >> extra) || !v.allFinite())
      fail(key, "expected three numbers separated by spaces, got '" + raw(key) + "'");
    return v;
  }

 private:
  static std::string unit_phrase(const KeySpec& spec) {
    return spec.key.unit.empty() || spec.key.unit == "-" ? "" : " in " + spec.key.unit;
  }
  void check_range(const KeySpec& spec, double v) const {
    const bool low = spec.min_open ? v <= spec.min : v < spec.min;
    if (low || v > spec.max) {
      std::ostringstream msg;
      msg << "value " << v << " out of range: " << spec.key.doc;
      fail(spec.key.name, msg.str());
    }
  }

  std::string label_;
  std::map<std::string, std::string> values_;
  std::map<std::string, Origin> origins_;
  std::map<std::string, long long> order_;
  long long sets_ = 0;
};

po::options_description make_description() {
  po::options_description desc;
  for (const KeySpec& s : key_specs()) desc.add_options()(s.key.name.c_str(), po::value<std::string>());
  return desc;
}

// An `include = FILE` line of a scene file.
struct IncludeLine {
  int line = 0;
  std::string file;  // as written
};

struct ScannedText {
  std::map<std::string, int> lines;  // key -> line number
  std::vector<IncludeLine> includes;
  std::string body;  // the text with the include lines blanked (same line numbers), for Boost's parser
};

// Scans the file the way Boost's config parser reads it, to attach line numbers and catch what Boost
// reports without them: unknown keys, keys in the wrong section, repeats, malformed lines. Takes the
// include lines out, which Boost would not know.
ScannedText scan_lines(const std::string& text, const std::string& label) {
  ScannedText out;
  std::istringstream in(text);
  std::string raw_line, section;
  for (int number = 1; std::getline(in, raw_line); ++number) {
    std::string line = raw_line;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    line = trim(line);
    if (line.empty()) {
      out.body += raw_line + "\n";
      continue;
    }
    if (line.front() == '[') {
      if (line.back() != ']' || line.size() < 3)
        throw InputError(input_location(label, number, "") + ": malformed section header '" + line + "'");
      section = trim(line.substr(1, line.size() - 2));
      out.body += raw_line + "\n";
      continue;
    }
    const auto eq = line.find('=');
    if (eq == std::string::npos)
      throw InputError(input_location(label, number, "") + ": expected 'key = value' or '[section]', got '" +
                       line + "'");
    const std::string name = trim(line.substr(0, eq));
    if (name == "include") {
      if (!section.empty())
        throw InputError(input_location(label, number, "include") +
                         ": include = FILE must come before the first [section] (found in [" + section +
                         "])");
      const std::string file = trim(line.substr(eq + 1));
      if (file.empty()) throw InputError(input_location(label, number, "include") + ": expected a file name");
      out.includes.push_back({number, file});
      out.body += "\n";
      continue;
    }
    out.body += raw_line + "\n";
    const std::string key = section.empty() ? name : section + "." + name;
    if (find_spec(key) == nullptr) {
      std::string hint;
      const std::string leaf = key.substr(key.rfind('.') + 1);
      for (const KeySpec& s : key_specs()) {
        if (s.key.name.substr(s.key.name.rfind('.') + 1) == leaf)
          hint += (hint.empty() ? "; it belongs in section [" : " or [") +
                  s.key.name.substr(0, s.key.name.rfind('.')) + "]";
      }
      if (!hint.empty())
        hint += " (run polydem-solve --list-keys for all keys)";
      else
        hint = "; run polydem-solve --list-keys for the accepted keys";
      throw InputError(input_location(label, number, key) + ": unknown key" +
                       (section.empty() ? "" : " in section [" + section + "]") + hint);
    }
    auto [it, inserted] = out.lines.emplace(key, number);
    if (!inserted)
      throw InputError(input_location(label, number, key) + ": key given twice (first on line " +
                       std::to_string(it->second) + ")");
  }
  return out;
}

std::string read_file_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Reads one scene file into `values`: first the files it includes (each in turn, recursively), then its
// own keys, so a file's values replace those of the files it includes. `chain` holds the files being read,
// to refuse an include cycle.
void read_layer(const std::string& text, const std::string& label, const std::string& dir,
                const po::options_description& desc, Values& values, std::vector<std::string>& chain,
                std::vector<std::string>& files) {
  constexpr std::size_t kMaxIncludeDepth = 16;
  const ScannedText scanned = scan_lines(text, label);
  for (const IncludeLine& include : scanned.includes) {
    std::filesystem::path file(include.file);
    if (file.is_relative()) file = std::filesystem::path(dir) / file;
    const std::string where = input_location(label, include.line, "include");
    if (!std::filesystem::is_regular_file(file)) throw InputError(where + ": cannot open " + file.string());
    const std::string canonical = std::filesystem::weakly_canonical(file).string();
    if (std::find(chain.begin(), chain.end(), canonical) != chain.end())
      throw InputError(where + ": " + file.string() + " is already being read (an include cycle)");
    if (chain.size() >= kMaxIncludeDepth)
      throw InputError(where + ": includes nested deeper than " + std::to_string(kMaxIncludeDepth));
    std::ifstream probe(file);
    if (!probe) throw InputError(where + ": cannot open " + file.string());
    chain.push_back(canonical);
    files.push_back(file.string());
    const std::string parent = file.parent_path().string();
    read_layer(read_file_text(file), file.string(), parent.empty() ? "." : parent, desc, values, chain,
               files);
    chain.pop_back();
  }
  try {
    std::istringstream in(scanned.body);
    const po::parsed_options parsed = po::parse_config_file(in, desc, false);
    for (const po::option& o : parsed.options) {
      values.set(o.string_key, o.value.empty() ? "" : trim(o.value.front()),
                 Origin{label, scanned.lines.at(o.string_key), false, dir});
    }
  } catch (const po::error& e) {
    throw InputError(label + ": " + e.what());
  }
}

// FNV-1a, 64 bit: the scene's input hash (Scene::input_hash).
void hash_bytes(std::uint64_t& hash, std::string_view bytes) {
  for (unsigned char c : bytes) {
    hash ^= c;
    hash *= 0x100000001b3ULL;
  }
}

// A cluster template from a .clu file: mass properties of the union of its spheres, body frame on the
// principal axes (cluster_shape.hpp).
ShapeTemplate load_cluster_template(const std::string& path, const std::string& name, double density,
                                    double scale) {
  ClusterFile file = read_cluster_file(path);
  for (SubSphere& s : file.spheres) s.centre *= scale, s.radius *= scale;
  if (file.spheres.size() > 256) throw InputError(path + ": more than 256 sub-spheres are not supported");
  const ClusterShape cluster(file.spheres, path);
  std::vector<Vec3> centers;
  std::vector<double> radii;
  for (const SubSphere& s : cluster.spheres()) centers.push_back(s.centre), radii.push_back(s.radius);
  ShapeTemplate t = make_cluster_template(name, std::move(centers), std::move(radii), density,
                                          cluster.mass(density), cluster.principal_inertia(density));
  t.summary = cluster.summary(density);
  return t;
}

// The file of a shipped shape (cls1.clu, cube.obj, ...): in particles.mesh_dir; when that key was left at
// its default and the directory lacks the file, in the shipped mesh directories (shipped_data.hpp), so a
// scene copied out of hoppers/ still finds them. A directory written in the scene is taken at its word.
std::filesystem::path shipped_shape_file(const Values& v, const std::string& file_name) {
  namespace fs = std::filesystem;
  const fs::path first = v.path("particles.mesh_dir", v.raw("particles.mesh_dir")) / file_name;
  std::error_code error;
  if (fs::is_regular_file(first, error)) return first;
  if (!v.is_default("particles.mesh_dir"))
    v.fail("particles.mesh_dir",
           first.lexically_normal().string() +
               " does not exist (the key names the directory of polydem's shipped shapes; "
               "left out, the installed ones are found)");
  std::string tried = first.parent_path().lexically_normal().string();
  for (const fs::path& dir : shipped_mesh_dirs()) {
    if (fs::is_regular_file(dir / file_name, error)) return dir / file_name;
    tried += ", " + dir.string();
  }
  v.fail("particles.shape", "the shipped shape file " + file_name + " is in none of " + tried +
                                "; set particles.mesh_dir to the directory that holds polydem's meshes/");
}

// build_scene's phases, in the order it runs them (so a scene with several bad keys is told of the same
// one first): the hopper, the particle shape, the contact settings, the walls, the run's controls, the
// fill, the time step, and last the resolved keys and their hash.

// The hopper's keys, checked against each other. The orifice keys are the ones that gave the orifice's
// width and depth (hopper.orifice_side or a side key, whichever was set later): the scene's resolved
// values are read through them.
struct HopperKeys {
  HopperDesign design;
  std::string width_key, depth_key;
};

HopperKeys read_hopper(const Values& v) {
  HopperKeys h;
  HopperDesign& d = h.design;
  d.width = v.real("hopper.width");
  d.depth = v.real("hopper.depth");
  d.height = v.real("hopper.height");
  d.hopper_angle_deg = v.real("hopper.hopper_angle_deg");
  // A square orifice is one key (hopper.orifice_side), so the smaller orifice of designs 2, 4 and 6 is
  // changed in one place; the two side keys remain for rectangular ones. Whichever was set later wins,
  // so --set hopper.orifice_width changes a design's orifice in x only.
  const bool square = !v.raw("hopper.orifice_side").empty();
  h.width_key =
      square ? v.later("hopper.orifice_side", "hopper.orifice_width") : std::string("hopper.orifice_width");
  h.depth_key =
      square ? v.later("hopper.orifice_side", "hopper.orifice_depth") : std::string("hopper.orifice_depth");
  d.orifice_width = v.real(h.width_key);
  d.orifice_depth = v.real(h.depth_key);
  d.gate_open_start = v.real("hopper.gate_open_start");
  d.gate_open_end = v.real("hopper.gate_open_end");
  d.gate_gap = v.real("hopper.gate_gap");
  d.gate_margin = v.real("hopper.gate_margin");
  (void)v.integer("hopper.design");
  if (d.orifice_width >= d.width)
    v.fail(h.width_key, "orifice (" + v.raw(h.width_key) +
                            " m) must be narrower than the box (hopper.width = " + v.raw("hopper.width") +
                            " m)");
  if (d.orifice_depth >= d.depth)
    v.fail(h.depth_key, "orifice (" + v.raw(h.depth_key) +
                            " m) must be narrower than the box (hopper.depth = " + v.raw("hopper.depth") +
                            " m)");
  if (d.gate_open_end <= d.gate_open_start)
    v.fail("hopper.gate_open_end",
           "must be later than hopper.gate_open_start (" + v.raw("hopper.gate_open_start") + " s)");
  return h;
}

// A polyhedron template from a mesh file, scaled so that particles.sizing holds: the mesh's bounding
// radius (inscribed, as the file is), or its nearest face at that radius (circumscribed).
ShapeTemplate load_polyhedron_template(const std::string& file, const std::string& shape, double density,
                                       double scale, bool circumscribed) {
  auto polyhedron = std::make_shared<PolyhedronShape>(PolyhedronShape::read(file, scale));
  if (circumscribed) {
    double nearest = std::numeric_limits<double>::infinity();
    for (const PolyhedronFace& f : polyhedron->faces()) nearest = std::min(nearest, f.offset);
    scale *= polyhedron->bounding_radius() / nearest;
    polyhedron = std::make_shared<PolyhedronShape>(PolyhedronShape::read(file, scale));
  }
  return make_polyhedron_template(shape, std::move(polyhedron), density);
}

// The particles' template (particles.shape: a sphere, a shipped or named cluster file, a shipped or named
// mesh) and the multi-point rule, into the scene.
void read_particles(const Values& v, const HopperDesign& d, Scene& scene) {
  const std::string shape = v.raw("particles.shape");
  const double diameter = v.real("particles.diameter");
  const double density = v.real("particles.density");
  const std::string multi = v.raw("particles.multi_contact");
  if (multi == "mean") {
    scene.multi_contact = MultiContact::kMean;
  } else if (multi == "sum") {
    scene.multi_contact = MultiContact::kSum;
  } else {
    v.fail("particles.multi_contact", "expected mean or sum, got '" + multi + "'");
  }
  if (diameter >= std::min(d.width, d.depth))
    v.fail("particles.diameter", "particles of " + v.raw("particles.diameter") + " m do not fit the hopper");
  if (shape == "sphere") {
    scene.templates.push_back(make_sphere_template("sphere", diameter / 2.0, density));
    return;
  }
  const bool cluster = shape == "cls1" || shape == "cls2" || shape == "cls3" || shape == "cluster";
  const bool polyhedron = shape == "ps1" || shape == "ps2" || shape == "ps3" || shape == "polyhedron";
  if (!cluster && !polyhedron)
    v.fail("particles.shape",
           "unknown shape '" + shape +
               "'; expected sphere, cls1, cls2, cls3, ps1, ps2, ps3, cluster or polyhedron");
  // A named file (shape = cluster or polyhedron) is particles.shape_file; a shipped one is found by name.
  const bool named = shape == "cluster" || shape == "polyhedron";
  const std::string shipped = cluster ? shape + ".clu" : shape == "ps3" ? "cube.obj" : shape + ".obj";
  const std::filesystem::path file =
      named ? v.path("particles.shape_file", v.raw("particles.shape_file")) : shipped_shape_file(v, shipped);
  if (file.empty())
    v.fail("particles.shape_file",
           cluster ? "shape = cluster needs a template file" : "shape = polyhedron needs a mesh file");
  scene.input_files.push_back(file.string());
  const std::string sizing = v.raw("particles.sizing");
  if (polyhedron && sizing != "inscribed" && sizing != "circumscribed")
    v.fail("particles.sizing", "expected inscribed or circumscribed, got '" + sizing + "'");
  // Read before the file, whose errors are reported against the shape's key: a bad scale is its own.
  const double scale = v.real("particles.shape_scale");
  try {
    scene.templates.push_back(
        cluster ? load_cluster_template(file.string(), shape, density, scale)
                : load_polyhedron_template(file.string(), shape, density, scale, sizing == "circumscribed"));
  } catch (const InputError& e) {
    v.fail(named ? "particles.shape_file" : "particles.shape", e.what());
  }
  scene.notes.push_back(scene.templates.back().summary);
}

PolyhedronContact read_polyhedron_contact(const Values& v) {
  PolyhedronContact poly;
  const std::string plane = v.raw("polyhedra.common_plane");
  if (plane == "fcp") {
    poly.plane.method = CommonPlaneMethod::kFastCommonPlane;
  } else if (plane == "cundall") {
    poly.plane.method = CommonPlaneMethod::kCundall;
  } else {
    v.fail("polyhedra.common_plane", "expected fcp or cundall, got '" + plane + "'");
  }
  const std::string points = v.raw("polyhedra.contact_points");
  if (points == "2") {
    poly.points.method = ContactPointMethod::kInsideVerticesAndEdgeCrossings;
  } else if (points == "1") {
    poly.points.method = ContactPointMethod::kPenetratingVertices;
  } else {
    v.fail("polyhedra.contact_points",
           "expected 1 or 2 (the paper's approaches #1 and #2), got '" + points + "'");
  }
  poly.plane.separation_growth = v.real("polyhedra.separation_growth");
  if (v.raw("polyhedra.wall_prism_depth") != "auto") {
    const std::string& text = v.raw("polyhedra.wall_prism_depth");
    char* end = nullptr;
    poly.wall_prism_depth = std::strtod(text.c_str(), &end);
    if (text.empty() || end != text.c_str() + text.size() || !(poly.wall_prism_depth > 0.0) ||
        !std::isfinite(poly.wall_prism_depth))
      v.fail("polyhedra.wall_prism_depth", "expected auto or a depth in m > 0, got '" + text + "'");
  }
  return poly;
}

// The contact model of one section of keys: particles (particle-particle) or walls (particle-wall).
ContactModel read_contact_model(const Values& v, const std::string& section) {
  ContactModel m;
  m.normal_stiffness = v.real(section + ".stiffness");
  m.tangential_stiffness = v.real(section + ".tangential_stiffness_ratio") * m.normal_stiffness;
  m.restitution = v.real(section + ".restitution");
  m.friction = v.real(section + ".friction");
  const std::string law = v.raw(section + ".contact_law");
  if (law == "linear") {
    m.law = ContactLaw::kLinear;
  } else if (law == "hertz") {
    m.law = ContactLaw::kHertzMindlin;
  } else {
    v.fail(section + ".contact_law", "expected linear or hertz, got '" + law + "'");
  }
  m.youngs_modulus = v.real(section + ".youngs_modulus");
  m.poisson_ratio = v.real(section + ".poisson_ratio");
  return m;
}

// The walls.meshes files (a list separated by spaces), as walls after the hopper's own.
void add_wall_meshes(const Values& v, Scene& scene) {
  std::istringstream meshes(v.raw("walls.meshes"));
  const double scale = v.real("walls.mesh_scale");
  std::string file;
  while (meshes >> file) {
    const std::filesystem::path p = v.path("walls.meshes", file);
    scene.input_files.push_back(p.string());
    try {
      scene.walls.push_back(read_wall_mesh(p.string(), p.stem().string(), scale));
    } catch (const InputError& e) {
      v.fail("walls.meshes", e.what());
    }
  }
}

// What the run measures and when it stops: the mass probe and the sink below the orifice, the flow
// stop, the neighbour skin and the output intervals.
void read_run_controls(const Values& v, const HopperDesign& d, const HopperGeometry& geo,
                       const ShapeTemplate& shape, Scene& scene) {
  scene.probe.floor_z = geo.floor_z;
  scene.probe.gate_open_start = d.gate_open_start;
  scene.probe.gate_open_end = d.gate_open_end;
  scene.stop.enabled = v.boolean("stop.enabled");
  scene.stop.idle_time = v.real("stop.idle_time");
  scene.stop.kinetic_energy = v.real("stop.kinetic_energy");
  scene.stop.max_speed = v.real("stop.max_speed");
  scene.stop.margin = v.real("stop.margin");
  const double sink_depth = v.real("sink.depth");
  if (sink_depth <= shape.bounding_radius + d.gate_gap)
    v.fail("sink.depth", "must exceed the body radius plus the gate gap (" +
                             std::to_string(shape.bounding_radius + d.gate_gap) +
                             " m) so bodies leave only after passing the orifice");
  scene.probe.sink_z = geo.floor_z - sink_depth;

  scene.skin = v.real("neighbour.skin");
  scene.output.frame_interval = v.real("output.frame_interval");
  scene.output.mass_interval = v.real("output.mass_interval");
  scene.output.checkpoint_interval = v.real("output.checkpoint_interval");
}

FillSpec read_fill_spec(const Values& v) {
  FillSpec fill;
  fill.mass = v.real("fill.mass");
  fill.seed = static_cast<std::uint64_t>(v.integer("fill.seed"));
  fill.spacing_factor = v.real("fill.spacing_factor");
  if (v.raw("fill.lattice") == "fcc") {
    fill.lattice = FillLattice::kFcc;
  } else if (v.raw("fill.lattice") == "cubic") {
    fill.lattice = FillLattice::kCubic;
  } else {
    v.fail("fill.lattice", "expected fcc or cubic, got '" + v.raw("fill.lattice") + "'");
  }
  fill.jitter = v.real("fill.jitter");
  fill.clearance = v.real("fill.clearance");
  if (v.raw("fill.pour") == "auto") {
    fill.pour = true;
  } else if (v.raw("fill.pour") == "off") {
    fill.pour = false;
  } else {
    v.fail("fill.pour", "expected auto or off, got '" + v.raw("fill.pour") + "'");
  }
  fill.pour_height = v.real("fill.pour_height");
  return fill;
}

// The bodies at t = 0 and the batches poured after, and the loader's note of them: the body count and
// the depth the bed should settle to.
void fill_scene(const Values& v, const FillSpec& fill, const HopperDesign& d, const HopperGeometry& geo,
                Scene& scene) {
  const ShapeTemplate& shape = scene.templates.back();
  scene.seed = fill.seed;
  try {
    FillPlan plan = fill_hopper(fill, shape, 0, geo.interior, scene.walls, "fill.mass");
    scene.bodies = std::move(plan.initial);
    scene.insertions = std::move(plan.batches);
  } catch (const InputError& e) {
    // The fill reports against fill.mass; prefix the location of that key.
    const std::string what = e.what();
    v.fail("fill.mass", what.substr(what.find(": ") + 2));
  }
  // The solid fraction of a poured random packing of spheres (about 0.6, docs/hoehner2012.md, Beverloo);
  // the measured bed is recorded in run.json when the gate starts to open.
  constexpr double kEstimatedSolidFraction = 0.6;
  std::size_t poured = 0;
  for (const InsertionBatch& b : scene.insertions) poured += b.bodies.size();
  const std::size_t total = scene.bodies.size() + poured;
  const double depth =
      bed_depth_estimate(geo.interior, geo.floor_z, static_cast<double>(total) * shape.mass / shape.density,
                         kEstimatedSolidFraction);
  std::ostringstream note;
  note << "fill: " << total << " bodies of " << shape.mass * 1e3 << " g (" << total * shape.mass << " kg): ";
  if (poured == 0) {
    note << "all on the lattice at t = 0";
  } else {
    scene.insertion_deadline = d.gate_open_start;
    note << scene.bodies.size() << " on the lattice at t = 0, " << poured << " poured in "
         << scene.insertions.size()
         << " batch(es) once the bed has settled below z = " << scene.insertions.front().clear_below
         << " m (all before the gate opens at " << d.gate_open_start << " s)";
  }
  if (std::isfinite(depth))
    note << "; settled at a solid fraction of " << kEstimatedSolidFraction << " the bed would stand about "
         << std::setprecision(2) << depth
         << " m deep (an estimate; run.json records the bed measured when the gate starts to open)";
  scene.notes.push_back(note.str());
}

// time.dt = auto: at most t_c / 50 of the scene's shortest contact, and a whole fraction of the mass
// interval so records and frames fall on steps. Then the intervals are checked against the step.
void choose_time_step(const Values& v, bool auto_step, Scene& scene) {
  if (auto_step) {
    const ShortestContact c = shortest_contact(scene);
    const double interval = scene.output.mass_interval;
    const double contact_step = c.duration / kAutoStepsPerContact;
    scene.time_step = interval / std::ceil(interval / contact_step);
    std::ostringstream note;
    note << "time.dt = auto: " << scene.time_step << " s (shortest contact " << c.pair
         << ", t_c = " << c.duration << " s, / " << kAutoStepsPerContact << ")";
    scene.notes.push_back(note.str());
    // The step divides the mass interval, so an interval shorter than the contact's step sets the step
    // itself: the run is then that many times dearer than its contacts need. The interval suggested is
    // the contact's step rounded up to the three digits printed, so taking it silences the warning.
    if (interval < contact_step) {
      const double unit = std::pow(10.0, std::floor(std::log10(contact_step)) - 2.0);
      const double suggested = std::ceil(contact_step / unit) * unit;
      std::ostringstream warning;
      warning << "warning: time.dt = auto follows output.mass_interval = " << interval
              << " s, below the contact's step of " << contact_step << " s: the run takes "
              << std::setprecision(3) << contact_step / interval
              << " times the steps its contacts need. An output.mass_interval of at least " << suggested
              << " s lets the contact set the step (the step is the largest that divides the interval: for "
                 "an interval of k contact steps, within 1 + 1/k of the contact's)";
      scene.notes.push_back(warning.str());
    }
  }
  if (scene.output.frame_interval < scene.time_step)
    v.fail("output.frame_interval", "must be at least time.dt");
  if (scene.output.mass_interval < scene.time_step)
    v.fail("output.mass_interval", "must be at least time.dt");
}

// Every key's value as used (the orifice sides through the keys that gave them), and the input hash of
// those values and of the shape and mesh files.
void resolve_inputs(const Values& v, const HopperKeys& hopper, Scene& scene) {
  for (const KeySpec& s : key_specs()) {
    const std::string& name = s.key.name;
    scene.resolved.emplace_back(name, v.raw(name == "hopper.orifice_width"   ? hopper.width_key
                                            : name == "hopper.orifice_depth" ? hopper.depth_key
                                                                             : name));
  }
  scene.input_hash = 0xcbf29ce484222325ULL;
  for (const auto& [key, value] : scene.resolved) hash_bytes(scene.input_hash, key + "=" + value + "\n");
  // Shape and mesh files change the input without changing a key (scene files only through their keys,
  // and they are added to input_files after this).
  for (const std::string& file : scene.input_files) hash_bytes(scene.input_hash, read_file_text(file));
}

Scene build_scene(const Values& v, const std::string& label) {
  Scene scene;
  scene.source = label;
  if (v.raw("scene.units") != "SI")
    v.fail("scene.units", "only SI is supported, got '" + v.raw("scene.units") + "'");

  const bool auto_step = v.raw("time.dt") == "auto";
  if (!auto_step) scene.time_step = v.real("time.dt");
  scene.end_time = v.real("time.end_time");
  scene.allow_coarse_step = v.boolean("time.allow_coarse_step");
  scene.gravity = v.vector("world.gravity");
  scene.sleep.enabled = v.boolean("world.sleep");
  scene.sleep.speed = v.real("world.sleep_speed");
  scene.sleep.time = v.real("world.sleep_time");

  const HopperKeys hopper = read_hopper(v);
  const HopperDesign& d = hopper.design;
  read_particles(v, d, scene);
  scene.polyhedron_contact = read_polyhedron_contact(v);
  scene.particle_particle = read_contact_model(v, "particles");
  scene.particle_wall = read_contact_model(v, "walls");

  HopperGeometry geo = build_hopper(d, label);
  scene.walls = std::move(geo.walls);
  add_wall_meshes(v, scene);
  read_run_controls(v, d, geo, scene.templates.back(), scene);
  // A sleeping body has zero velocity and does not creep, so the stop's energy and speed bounds hold
  // sooner than in the awake bed (bench/time_vs_error/README.md, "Sleep in the 15 kg cube bed").
  if (scene.sleep.enabled && scene.stop.enabled)
    scene.notes.push_back(
        "warning: world.sleep = on with stop.enabled = true: sleeping bodies do not creep, so the flow "
        "stop can end a run whose awake bed would still discharge (the design-1 cube bed asleep stopped "
        "at 5.70 s with 6.002 kg; awake it held 5.919 kg at 7.35 s and was still discharging); for a "
        "residual, run awake");
  fill_scene(v, read_fill_spec(v), d, geo, scene);
  choose_time_step(v, auto_step, scene);
  resolve_inputs(v, hopper, scene);
  check_time_step(scene);
  return scene;
}

}  // namespace

const std::vector<SceneKey>& scene_keys() {
  static const std::vector<SceneKey> keys = [] {
    std::vector<SceneKey> out;
    for (const KeySpec& s : key_specs()) {
      out.push_back(s.key);
      out.back().type = s.type;
      out.back().branchable = s.branchable;
    }
    return out;
  }();
  return keys;
}

Scene load_scene_text(const std::string& text, const std::string& label, const std::string& base_dir,
                      const std::vector<std::string>& overrides) {
  const po::options_description desc = make_description();

  Values values(label);
  for (const KeySpec& s : key_specs())
    values.set(s.key.name, s.key.default_value, Origin{label, 0, false, base_dir});
  std::vector<std::string> chain = {std::filesystem::weakly_canonical(label).string()};
  std::vector<std::string> scene_files = {label};
  read_layer(text, label, base_dir, desc, values, chain, scene_files);
  for (const std::string& o : overrides) {
    const auto eq = o.find('=');
    const std::string key = trim(o.substr(0, eq));
    if (eq == std::string::npos || key.empty())
      throw InputError("--set " + o + ": expected section.key=value");
    if (find_spec(key) == nullptr)
      throw InputError("--set " + key + ": unknown key; run polydem-solve --list-keys for the accepted keys");
    values.set(key, trim(o.substr(eq + 1)), Origin{"", 0, true, base_dir});
  }
  Scene scene = build_scene(values, label);
  scene.input_files.insert(scene.input_files.begin(), scene_files.begin(), scene_files.end());
  return scene;
}

Scene load_scene(const std::string& path, const std::vector<std::string>& overrides) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open scene file");
  std::ostringstream text;
  text << in.rdbuf();
  const std::string base = std::filesystem::path(path).parent_path().string();
  return load_scene_text(text.str(), path, base.empty() ? "." : base, overrides);
}

namespace {
constexpr const char* kBranchableNote = "; may differ in a branch (polydem-solve --branch)";
}  // namespace

void print_scene_keys(std::ostream& out, bool markdown) {
  if (markdown) {
    out << "| key | default | unit | meaning |\n|---|---|---|---|\n";
    for (const KeySpec& s : key_specs())
      out << "| `" << s.key.name << "` | "
          << (s.key.default_value.empty() ? "(empty)" : "`" + s.key.default_value + "`") << " | "
          << s.key.unit << " | " << s.key.doc << (s.branchable ? kBranchableNote : "") << " |\n";
    return;
  }
  for (const KeySpec& s : key_specs()) {
    out << std::left << std::setw(36) << s.key.name << " default " << std::setw(12)
        << (s.key.default_value.empty() ? "(empty)" : s.key.default_value) << " "
        << (s.key.unit.empty() ? "" : "[" + s.key.unit + "] ") << s.key.doc
        << (s.branchable ? kBranchableNote : "") << "\n";
  }
}

}  // namespace polydem
