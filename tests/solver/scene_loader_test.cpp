// Every class of bad input gives a one-line message naming the file, the line and the key, and the CLI
// exits with 2 without writing anything.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "polydem/error.hpp"
#include "polydem/run.hpp"
#include "test_scenes.hpp"

namespace polydem {
namespace {

namespace fs = std::filesystem;

const std::string kDesign1 = std::string(POLYDEM_SOURCE_DIR) + "/hoppers/design1.cfg";

std::string file_text(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The base file the six designs include: on its own a complete scene (design 1 at the key defaults).
std::string base_text() {
  return file_text(std::string(POLYDEM_SOURCE_DIR) + "/hoppers/hoehner2012.cfg");
}

// Replaces the first line that starts with `key =` (after indentation) by `replacement`.
std::string with_line(const std::string& text, const std::string& key, const std::string& replacement) {
  const std::regex line("(^|\n)" + key + " *=[^\n]*");
  std::string out =
      std::regex_replace(text, line, "$1" + replacement, std::regex_constants::format_first_only);
  EXPECT_NE(out, text) << key;
  return out;
}

int line_of(const std::string& text, const std::string& needle) {
  const auto at = text.find(needle);
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
}

// Loads `text` and returns the error message (empty if it loaded).
std::string error_of(const std::string& text, const std::vector<std::string>& overrides = {}) {
  try {
    load_scene_text(text, "bad.cfg", std::string(POLYDEM_SOURCE_DIR) + "/hoppers", overrides);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(SceneLoader, Design1Loads) {
  const Scene s = test::design1({});
  EXPECT_EQ(s.bodies.size(), 1930u);  // 15 kg / 7.77 g
  // time.dt = auto: the largest step <= t_c / 50 that divides the 1 ms mass interval.
  const double tc = shortest_contact(s).duration;
  EXPECT_LE(s.time_step, tc / 50.0);
  EXPECT_GT(s.time_step, tc / 51.0);
  EXPECT_NEAR(1e-3 / s.time_step, std::round(1e-3 / s.time_step), 1e-9);
  EXPECT_EQ(s.walls.back().name, "gate");
}

TEST(SceneLoader, MissingFile) {
  try {
    load_scene("/no/such/scene.cfg");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "/no/such/scene.cfg: cannot open scene file");
  }
}

TEST(SceneLoader, UnknownKeyNamesFileLineAndKey) {
  const std::string text = with_line(base_text(), "density", "densty = 950");
  EXPECT_EQ(error_of(text).rfind("bad.cfg:" + std::to_string(line_of(text, "densty")) +
                                     ": particles.densty: unknown key in section [particles]",
                                 0),
            0u)
      << error_of(text);
}

TEST(SceneLoader, KeyInWrongSectionSaysWhereItBelongs) {
  std::string text = base_text();
  text = with_line(text, "gate_margin", "gate_margin = 0.01\ndensity = 950");
  const std::string e = error_of(text);
  EXPECT_NE(e.find("hopper.density: unknown key in section [hopper]; it belongs in section [particles]"),
            std::string::npos)
      << e;
}

TEST(SceneLoader, WrongTypeNamesTheUnit) {
  const std::string text = with_line(base_text(), "width", "width = wide");
  EXPECT_EQ(error_of(text), "bad.cfg:" + std::to_string(line_of(text, "width = wide")) +
                                ": hopper.width: expected a number in m, got 'wide'");
  EXPECT_NE(error_of(with_line(base_text(), "allow_coarse_step", "allow_coarse_step = maybe"))
                .find("time.allow_coarse_step: expected true or false, got 'maybe'"),
            std::string::npos);
}

TEST(SceneLoader, OutOfRangeValues) {
  const std::string density = error_of(with_line(base_text(), "density", "density = -950"));
  EXPECT_NE(density.find("particles.density: value -950 out of range"), std::string::npos) << density;
  const std::string friction = error_of(with_line(base_text(), "friction", "friction = 11"));
  EXPECT_NE(friction.find("particles.friction: value 11 out of range"), std::string::npos) << friction;
  const std::string orifice = error_of(base_text(), {"hopper.orifice_width=0.5"});
  EXPECT_EQ(orifice.rfind("--set hopper.orifice_width: orifice (0.5 m) must be narrower than the box", 0), 0u)
      << orifice;
  EXPECT_EQ(error_of(base_text(), {"output.frame_interval=1e-7"}),
            "--set output.frame_interval: must be at least time.dt");
  const std::string e = error_of(base_text(), {"particles.restitution=0"});
  EXPECT_NE(e.find("particles.restitution: value 0 out of range"), std::string::npos) << e;
}

TEST(SceneLoader, ParticlesThatDoNotFit) {
  const std::string e = error_of(base_text(), {"fill.mass=100"});
  const long long needed = std::llround(100.0 / test::design1({}).templates[0].mass);
  EXPECT_NE(e.find("--set fill.mass: 100 kg needs " + std::to_string(needed) + " bodies but the fcc lattice"),
            std::string::npos)
      << e;
}

TEST(SceneLoader, MalformedLinesAndRepeats) {
  std::string text = base_text() + "\n[output]\nthis line has no equals sign\n";
  EXPECT_NE(error_of(text).find("expected 'key = value' or '[section]'"), std::string::npos);
  text = base_text() + "\n[output]\nframe_interval = 0.1\n";
  EXPECT_NE(error_of(text).find("output.frame_interval: key given twice (first on line"), std::string::npos)
      << error_of(text);
  EXPECT_NE(error_of(base_text(), {"nonsense"}).find("--set nonsense: expected section.key=value"),
            std::string::npos);
  EXPECT_NE(error_of(base_text(), {"particles.colour=red"}).find("--set particles.colour: unknown key"),
            std::string::npos);
}

TEST(SceneLoader, TimeStepTooCoarseForTheContact) {
  const std::string e = error_of(base_text(), {"time.dt=1e-4"});
  EXPECT_NE(e.find("time.dt: time step 0.0001 s resolves the shortest contact"), std::string::npos) << e;
  EXPECT_EQ(error_of(base_text(), {"time.dt=1e-4", "time.allow_coarse_step=true"}), "");
}

// With time.dt = auto the step divides the mass interval, so a tiny interval sets a tiny step; the loader
// says so, with the factor, rather than silently running the scene a thousand times dearer.
TEST(SceneLoader, MassIntervalBelowTheContactStepIsWarnedOf) {
  auto warning = [](const std::vector<std::string>& overrides) {
    const Scene scene =
        load_scene_text(base_text(), "bad.cfg", std::string(POLYDEM_SOURCE_DIR) + "/hoppers", overrides);
    for (const std::string& n : scene.notes)
      if (n.rfind("warning: time.dt = auto follows output.mass_interval", 0) == 0) return n;
    return std::string();
  };
  const Scene fine = load_scene_text(base_text(), "bad.cfg", std::string(POLYDEM_SOURCE_DIR) + "/hoppers",
                                     {"time.dt=auto", "output.mass_interval=1e-9"});
  EXPECT_DOUBLE_EQ(fine.time_step, 1e-9);
  const std::string w = warning({"time.dt=auto", "output.mass_interval=1e-9"});
  EXPECT_NE(w.find("= 1e-09 s, below the contact's step of"), std::string::npos) << w;
  // The factor is the contact's step over the interval, and the interval it suggests is at least that
  // step, so taking it silences the warning (and the step is then the contact's, to within 1 + 1/k).
  const double contact_step = shortest_contact(fine).duration / 50.0;
  const auto number_after = [&w](const std::string& label) {
    const auto at = w.find(label);
    return at == std::string::npos ? 0.0 : std::stod(w.substr(at + label.size()));
  };
  EXPECT_NEAR(number_after("the run takes "), contact_step / 1e-9, 1e-2 * contact_step / 1e-9) << w;
  const double suggested = number_after("An output.mass_interval of at least ");
  EXPECT_GE(suggested, contact_step) << w;
  EXPECT_LE(suggested, 1.01 * contact_step) << w;
  const std::string interval = "output.mass_interval=" +
                               w.substr(w.find("at least ") + 9, w.find(" s lets") - w.find("at least ") - 9);
  EXPECT_EQ(warning({"time.dt=auto", interval}), "") << interval;
  EXPECT_EQ(warning({"time.dt=auto"}), "");
  // A fixed step is the user's choice: only time.dt = auto is warned of (1e-5 s is below the contact's
  // step of about 1.25e-5 s here, and the scene loads without the warning).
  EXPECT_EQ(warning({"time.dt=1e-6", "output.mass_interval=1e-5"}), "");
}

// Sleep brings the flow stop forward (bench/time_vs_error/README.md): the loader says so when both are on.
TEST(SceneLoader, SleepWithTheFlowStopIsWarnedOf) {
  auto warned = [](const std::vector<std::string>& overrides) {
    const Scene scene =
        load_scene_text(base_text(), "bad.cfg", std::string(POLYDEM_SOURCE_DIR) + "/hoppers", overrides);
    return std::any_of(scene.notes.begin(), scene.notes.end(), [](const std::string& n) {
      return n.rfind("warning: world.sleep = on with stop.enabled = true", 0) == 0;
    });
  };
  EXPECT_TRUE(warned({"world.sleep=on", "stop.enabled=true"}));
  EXPECT_FALSE(warned({"world.sleep=on", "stop.enabled=false"}));
  EXPECT_FALSE(warned({"world.sleep=off", "stop.enabled=true"}));
}

TEST(SceneLoader, OverridesWin) {
  const Scene s = test::design1({"particles.friction=0.4", "fill.mass=1"});
  EXPECT_DOUBLE_EQ(s.particle_particle.friction, 0.4);
  EXPECT_EQ(s.bodies.size(), 129u);
}

TEST(SceneLoader, ExtraWallMeshesResolveAgainstTheSceneFile) {
  const fs::path dir = fs::temp_directory_path() / ("polydem_meshes_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  // A baffle plate across the box at mid-height, in millimetres (scaled by walls.mesh_scale).
  std::ofstream(dir / "baffle.stl")
      << "solid baffle\n"
         "facet normal 0 0 1\n outer loop\n  vertex -100 -100 600\n"
         "  vertex 100 -100 600\n  vertex 100 100 600\n endloop\nendfacet\nendsolid baffle\n";
  const std::string text =
      with_line(with_line(base_text(), "meshes", "meshes = baffle.stl"), "mesh_scale", "mesh_scale = 0.001");
  const Scene s = load_scene_text(text, "scene.cfg", dir.string(), {"fill.mass=1"});
  const Wall& baffle = s.walls.back();
  EXPECT_EQ(baffle.name, "baffle");
  ASSERT_EQ(baffle.vertices.size(), 3u);
  EXPECT_DOUBLE_EQ(baffle.vertices[0].z(), 0.6);
  // A missing mesh names the key and the file.
  const std::string e = error_of(with_line(base_text(), "meshes", "meshes = nowhere.stl"));
  EXPECT_NE(e.find("walls.meshes"), std::string::npos) << e;
  EXPECT_NE(e.find("nowhere.stl: mesh file not found"), std::string::npos) << e;
  fs::remove_all(dir);
}

TEST(SceneLoader, PolyhedronShapesLoadWithTheirMassProperties) {
  // 15 kg of each committed polyhedron (docs/hoehner2012.md, Particles; reading A: vertices on the 25 mm
  // sphere).
  const Scene ps1 = test::design1({"particles.shape=ps1"});
  EXPECT_EQ(ps1.templates[0].kind, ShapeKind::kPolyhedron);
  EXPECT_EQ(ps1.templates[0].polyhedron->triangle_count(), 112);
  EXPECT_EQ(ps1.bodies.size(), 2228u);
  const Scene cube = test::design1({"particles.shape=ps3", "fill.spacing_factor=1.02"});
  const double edge = 0.025 / std::sqrt(3.0);
  EXPECT_NEAR(cube.templates[0].mass, 950.0 * edge * edge * edge, 1e-12);
  EXPECT_NEAR(cube.templates[0].bounding_radius, 0.0125, 1e-12);
  EXPECT_EQ(cube.bodies.size(), 5251u);
  EXPECT_EQ(cube.polyhedron_contact.points.method, ContactPointMethod::kInsideVerticesAndEdgeCrossings);
  EXPECT_EQ(cube.polyhedron_contact.plane.method, CommonPlaneMethod::kFastCommonPlane);
  // Reading B: the cube's edge becomes d.
  const Scene b = test::design1({"particles.shape=ps3", "particles.sizing=circumscribed", "fill.mass=2"});
  EXPECT_NEAR(b.templates[0].mass, 950.0 * 0.025 * 0.025 * 0.025, 1e-12);
  const Scene one = test::design1({"particles.shape=ps2", "polyhedra.contact_points=1",
                                   "polyhedra.common_plane=cundall", "polyhedra.separation_growth=2"});
  EXPECT_EQ(one.polyhedron_contact.points.method, ContactPointMethod::kPenetratingVertices);
  EXPECT_EQ(one.polyhedron_contact.plane.method, CommonPlaneMethod::kCundall);
  EXPECT_EQ(one.polyhedron_contact.plane.separation_growth, 2.0);
  EXPECT_EQ(wall_prism_depth(one), 0.5 * one.templates[0].bounding_radius);
  EXPECT_EQ(wall_prism_depth(test::design1({})), 0.0);  // no polyhedra, no prisms
}

TEST(SceneLoader, BadPolyhedronKeysNameTheKey) {
  const std::string text = base_text();
  EXPECT_NE(
      error_of(text, {"particles.shape=ps3", "fill.pour=off"}).find("fill.mass: 15 kg needs 5251 bodies"),
      std::string::npos);
  EXPECT_EQ(error_of(text, {"particles.shape=ps1", "polyhedra.contact_points=3"}),
            "--set polyhedra.contact_points: expected 1 or 2 (the paper's approaches #1 and #2), got '3'");
  EXPECT_EQ(error_of(text, {"particles.shape=ps1", "polyhedra.common_plane=gjk"}),
            "--set polyhedra.common_plane: expected fcp or cundall, got 'gjk'");
  EXPECT_EQ(error_of(text, {"particles.shape=ps1", "particles.sizing=huge"}),
            "--set particles.sizing: expected inscribed or circumscribed, got 'huge'");
  EXPECT_EQ(error_of(text, {"particles.shape=ps1", "polyhedra.wall_prism_depth=-1"}),
            "--set polyhedra.wall_prism_depth: expected auto or a depth in m > 0, got '-1'");
  EXPECT_NE(error_of(text, {"particles.shape=ps1", "polyhedra.separation_growth=1"})
                .find("--set polyhedra.separation_growth: value 1 out of range"),
            std::string::npos);
  // The scale is its own key's error, not the shape file's (it was once given both keys).
  for (const char* shape : {"particles.shape=ps2", "particles.shape=cls2"})
    EXPECT_EQ(error_of(text, {shape, "particles.shape_scale=abc"}),
              "--set particles.shape_scale: expected a number, got 'abc'")
        << shape;
  EXPECT_EQ(error_of(text, {"particles.shape=polyhedron"}),
            "bad.cfg: particles.shape_file: shape = polyhedron needs a mesh file");
  EXPECT_NE(error_of(text, {"particles.shape=ps1", "particles.mesh_dir=/no/such"}).find("/no/such/ps1.obj"),
            std::string::npos);
  // Polyhedron keys are checked for every shape, so a typo is caught before a polyhedron run needs it.
  EXPECT_EQ(error_of(text, {"polyhedra.contact_points=two"}),
            "--set polyhedra.contact_points: expected 1 or 2 (the paper's approaches #1 and #2), got 'two'");
  EXPECT_EQ(
      error_of(text, {"particles.shape=ps9"}),
      "--set particles.shape: unknown shape 'ps9'; expected sphere, cls1, cls2, cls3, ps1, ps2, ps3, cluster "
      "or polyhedron");
}

TEST(SceneLoader, BadPolyhedronMeshNamesTheFileAndFace) {
  // An open mesh: a cube with one triangle missing.
  const fs::path dir = fs::temp_directory_path() / ("polydem_open_mesh_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path mesh = dir / "open.obj";
  {
    std::ofstream out(mesh);
    out << "v 0 0 0\nv 0.01 0 0\nv 0.01 0.01 0\nv 0 0.01 0\nv 0 0 0.01\nv 0.01 0 0.01\nv 0.01 0.01 0.01\n"
           "v 0 0.01 0.01\nf 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\n"
           "f 3 4 8\nf 3 8 7\nf 4 1 5\n";
  }
  const std::string e =
      error_of(base_text(), {"particles.shape=polyhedron", "particles.shape_file=" + mesh.string()});
  EXPECT_EQ(e.rfind("--set particles.shape_file: " + mesh.string(), 0), 0u) << e;
  EXPECT_NE(e.find("open"), std::string::npos) << e;
  fs::remove_all(dir);
}

// A scratch directory of scene files, removed at the end of the test.
class SceneDir {
 public:
  explicit SceneDir(const std::string& name)
      : path_(fs::temp_directory_path() / ("polydem_scenes_" + name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~SceneDir() { fs::remove_all(path_); }
  std::string write(const std::string& name, const std::string& text) const {
    const fs::path file = path_ / name;
    fs::create_directories(file.parent_path());
    std::ofstream(file) << text;
    return file.string();
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

std::string load_error(const std::string& file, const std::vector<std::string>& overrides = {}) {
  try {
    load_scene(file, overrides);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(SceneLoader, IncludedValuesAreReplacedByTheIncludingFile) {
  const Scene d2 = load_scene(std::string(POLYDEM_SOURCE_DIR) + "/hoppers/design2.cfg", {"fill.mass=1"});
  const Scene d5 = load_scene(std::string(POLYDEM_SOURCE_DIR) + "/hoppers/design5.cfg", {"fill.mass=1"});
  EXPECT_EQ(d2.probe.gate_open_start, 1.0);  // from hoehner2012.cfg
  EXPECT_EQ(d2.end_time, 20.0);
  EXPECT_TRUE(d2.stop.enabled);
  ASSERT_EQ(d2.input_files.size(), 2u);
  EXPECT_NE(d2.input_files[1].find("hoehner2012.cfg"), std::string::npos);
  // The design file's own keys: the orifice (one key for both sides) and the angle.
  const auto value = [](const Scene& s, const std::string& key) {
    for (const auto& [k, v] : s.resolved)
      if (k == key) return v;
    return std::string("(none)");
  };
  EXPECT_EQ(value(d2, "hopper.orifice_width"), "0.125");
  EXPECT_EQ(value(d2, "hopper.orifice_depth"), "0.125");
  EXPECT_EQ(value(d5, "hopper.hopper_angle_deg"), "60");
  EXPECT_EQ(value(d5, "hopper.design"), "5");
  // A file's own value replaces the included one; --set replaces both.
  SceneDir dir("layers");
  dir.write("base.cfg", "[fill]\nmass = 1.0\nseed = 3\n");
  const std::string top = dir.write("top.cfg", "include = base.cfg\n[fill]\nseed = 4\n");
  const Scene s = load_scene(top);
  EXPECT_EQ(s.bodies.size(), 129u);  // 1 kg of spheres from base.cfg
  EXPECT_EQ(s.seed, 4u);
  EXPECT_EQ(load_scene(top, {"fill.seed=5"}).seed, 5u);
}

TEST(SceneLoader, ErrorsInAnIncludedFileNameThatFileAndLine) {
  SceneDir dir("include_errors");
  const std::string base = dir.write("base.cfg", "[fill]\nmass = 1.0\n\n[particles]\ndensity = heavy\n");
  const std::string top = dir.write("top.cfg", "# a comment\ninclude = base.cfg\n[fill]\nseed = 2\n");
  EXPECT_EQ(load_error(top), base + ":5: particles.density: expected a number in kg/m^3, got 'heavy'");
  dir.write("unknown.cfg", "[fill]\nmas = 1.0\n");
  EXPECT_EQ(
      load_error(dir.write("t2.cfg", "include = unknown.cfg\n"))
          .rfind((dir.path() / "unknown.cfg").string() + ":2: fill.mas: unknown key in section [fill]", 0),
      0u);
  // A missing file, an include inside a section, a cycle: each names the including file's line.
  EXPECT_EQ(
      load_error(dir.write("t3.cfg", "\ninclude = nowhere.cfg\n")),
      (dir.path() / "t3.cfg").string() + ":2: include: cannot open " + (dir.path() / "nowhere.cfg").string());
  EXPECT_EQ(load_error(dir.write("t4.cfg", "[fill]\ninclude = base.cfg\n")),
            (dir.path() / "t4.cfg").string() +
                ":2: include: include = FILE must come before the first [section] (found in [fill])");
  dir.write("a.cfg", "include = b.cfg\n");
  dir.write("b.cfg", "include = a.cfg\n");
  const std::string cycle = load_error((dir.path() / "a.cfg").string());
  EXPECT_EQ(cycle, (dir.path() / "b.cfg").string() + ":1: include: " + (dir.path() / "a.cfg").string() +
                       " is already being read (an include cycle)");
  // A key twice in one file is an error, as before; once in each of two files is a replacement.
  EXPECT_NE(load_error(dir.write("t5.cfg", "include = base.cfg\n[fill]\nseed = 1\nseed = 2\n"))
                .find("fill.seed: key given twice (first on line 3)"),
            std::string::npos);
}

TEST(SceneLoader, PathsResolveAgainstTheFileThatWroteThem) {
  // The base lives in another directory and names the meshes relative to itself.
  SceneDir dir("paths");
  const std::string meshes = std::string(POLYDEM_SOURCE_DIR) + "/meshes";
  dir.write("shared/base.cfg", "[particles]\nshape = ps2\nmesh_dir = " +
                                   fs::relative(meshes, dir.path() / "shared").string() + "\n");
  const std::string top = dir.write("top.cfg", "include = shared/base.cfg\n[fill]\nmass = 0.1\n");
  const Scene s = load_scene(top);
  EXPECT_EQ(s.templates.at(0).kind, ShapeKind::kPolyhedron);
  EXPECT_EQ(fs::weakly_canonical(s.input_files.back()), fs::weakly_canonical(meshes + "/ps2.obj"));
  // A --set value resolves against the scene file, as it did before includes.
  EXPECT_NE(
      load_error(top, {"particles.mesh_dir=elsewhere"}).find((dir.path() / "elsewhere/ps2.obj").string()),
      std::string::npos)
      << load_error(top, {"particles.mesh_dir=elsewhere"});
}

// A scene copied out of hoppers/ (with its base file) has no ../meshes beside it: the named shapes are
// then found among the shipped meshes (here the source tree's, which this build knows), while a
// mesh_dir written in the scene is taken at its word and its error names the key.
TEST(SceneLoader, ACopiedSceneFindsTheShippedShapes) {
  SceneDir dir("copied");
  const std::string hoppers = std::string(POLYDEM_SOURCE_DIR) + "/hoppers/";
  dir.write("hoehner2012.cfg", file_text(hoppers + "hoehner2012.cfg"));
  const std::string design = dir.write("design3.cfg", file_text(hoppers + "design3.cfg"));
  ASSERT_FALSE(fs::exists(dir.path().parent_path() / "meshes" / "cube.obj"));
  for (const auto& [shape, file] :
       {std::pair<std::string, std::string>{"ps3", "cube.obj"}, {"cls2", "cls2.clu"}}) {
    const Scene s = load_scene(design, {"particles.shape=" + shape, "fill.mass=0.2"});
    ASSERT_FALSE(s.templates.empty()) << shape;
    EXPECT_EQ(fs::path(s.input_files.back()).filename(), file) << shape;
    EXPECT_TRUE(fs::exists(s.input_files.back())) << s.input_files.back();
  }
  const std::string written =
      dir.write("mine.cfg", "include = design3.cfg\n[particles]\nshape = ps3\nmesh_dir = shapes\n");
  const std::string error = load_error(written);
  EXPECT_EQ(error.rfind(written + ":4: particles.mesh_dir: " + (dir.path() / "shapes/cube.obj").string() +
                            " does not exist",
                        0),
            0u)
      << error;
}

TEST(SceneLoader, SquareOrificeIsOneKey) {
  const std::string design2 = std::string(POLYDEM_SOURCE_DIR) + "/hoppers/design2.cfg";
  const Scene four = load_scene(design2, {"fill.mass=1", "hopper.orifice_side=0.1"});
  const Wall& gate = four.walls.back();
  double x_max = -1.0, y_max = -1.0;
  for (const Vec3& p : gate.vertices) x_max = std::max(x_max, p.x()), y_max = std::max(y_max, p.y());
  EXPECT_DOUBLE_EQ(x_max, 0.05 + 0.01);  // half the orifice plus the gate margin, both ways
  EXPECT_DOUBLE_EQ(y_max, 0.05 + 0.01);
  // Whichever is set later wins: a side key after the design's orifice_side changes that side only.
  const auto value = [](const Scene& sc, const std::string& key) {
    for (const auto& [k, v] : sc.resolved)
      if (k == key) return v;
    return std::string("(none)");
  };
  const Scene wide = load_scene(design2, {"fill.mass=1", "hopper.orifice_width=0.15"});
  EXPECT_EQ(value(wide, "hopper.orifice_width"), "0.15");
  EXPECT_EQ(value(wide, "hopper.orifice_depth"), "0.125");
  EXPECT_EQ(
      value(load_scene(design2, {"fill.mass=1", "hopper.orifice_width=0.15", "hopper.orifice_side=0.1"}),
            "hopper.orifice_width"),
      "0.1");
  EXPECT_EQ(
      load_error(design2, {"hopper.orifice_side=0.3"}),
      "--set hopper.orifice_side: orifice (0.3 m) must be narrower than the box (hopper.depth = 0.2 m)");
}

TEST(SceneLoader, InputHashFollowsTheValuesAndTheShapeFiles) {
  SceneDir dir("hash");
  const std::string plain = dir.write("plain.cfg", "[fill]\nmass = 0.2\n");
  const std::string commented = dir.write("commented.cfg", "# same values\n\n[fill]\nmass = 0.20   # kg\n");
  const std::string layered = dir.write("layered.cfg", "include = plain.cfg\n");
  const std::uint64_t h = load_scene(plain).input_hash;
  EXPECT_EQ(load_scene(layered).input_hash, h);  // the same values from two files
  EXPECT_NE(load_scene(commented).input_hash, h) << "0.20 is written differently from 0.2";
  EXPECT_EQ(load_scene(commented, {"fill.mass=0.2"}).input_hash, h);
  EXPECT_NE(load_scene(plain, {"fill.seed=2"}).input_hash, h);
  // A shape file's bytes count, so an edited mesh is another input.
  const std::string cube = file_text(std::string(POLYDEM_SOURCE_DIR) + "/meshes/cube.obj");
  dir.write("m/cube.obj", cube);
  const std::vector<std::string> shape = {"particles.shape=polyhedron", "particles.shape_file=m/cube.obj",
                                          "time.dt=auto"};
  const std::uint64_t before = load_scene(plain, shape).input_hash;
  dir.write("m/cube.obj", cube + "# edited\n");
  EXPECT_NE(load_scene(plain, shape).input_hash, before);
}

TEST(SceneLoader, StopKeys) {
  const Scene s = test::design1(
      {"stop.idle_time=0.5", "stop.kinetic_energy=2e-6", "stop.max_speed=0.002", "stop.margin=0.25"});
  EXPECT_TRUE(s.stop.enabled);
  EXPECT_EQ(s.stop.idle_time, 0.5);
  EXPECT_EQ(s.stop.kinetic_energy, 2e-6);
  EXPECT_EQ(s.stop.max_speed, 0.002);
  EXPECT_EQ(s.stop.margin, 0.25);
  EXPECT_NE(error_of(base_text(), {"stop.idle_time=0"}).find("stop.idle_time: value 0 out of range"),
            std::string::npos);
  EXPECT_NE(error_of(base_text(), {"stop.enabled=sometimes"}).find("expected true or false"),
            std::string::npos);
}

TEST(SceneLoader, FillNoteGivesTheBodyCountAndTheBedDepth) {
  const Scene s = test::design1({});
  const auto fill = std::find_if(s.notes.begin(), s.notes.end(),
                                 [](const std::string& n) { return n.rfind("fill: 1930 bodies", 0) == 0; });
  ASSERT_NE(fill, s.notes.end()) << (s.notes.empty() ? "no notes" : s.notes.front());
  // 15 kg of PE at a solid fraction of 0.6 in the 0.4 x 0.2 m box: 15 / 950 / 0.6 / 0.08 = 0.33 m.
  EXPECT_NE(fill->find("about 0.33 m deep"), std::string::npos) << *fill;
}

TEST(SceneLoader, EveryKeyIsDocumented) {
  std::ifstream in(std::string(POLYDEM_SOURCE_DIR) + "/hoppers/README.md");
  std::stringstream doc;
  doc << in.rdbuf();
  for (const SceneKey& k : scene_keys())
    EXPECT_NE(doc.str().find("`" + k.name + "`"), std::string::npos) << k.name;
}

// --- the command line -----------------------------------------------------------------------------

int run_cli(const std::string& args) {
  const int status = std::system((std::string(POLYDEM_SOLVE_BIN) + " " + args + " > /dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

fs::path fresh_dir(const std::string& name) {
  fs::path p = fs::temp_directory_path() / ("polydem_cli_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

TEST(Cli, BadInputExitsTwoAndWritesNothing) {
  const fs::path out = fresh_dir("bad");
  EXPECT_EQ(run_cli(kDesign1 + " --set particles.density=-1 --out " + out.string()), 2);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(run_cli("/no/such.cfg --out " + out.string()), 2);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(run_cli("--no-such-option"), 2);
}

TEST(Cli, RefusesEarlierRunUnlessOverwrite) {
  const fs::path out = fresh_dir("again");
  const std::string args = kDesign1 + " --quiet --set fill.mass=0.2 --end-time 0.001 --out " + out.string();
  EXPECT_EQ(run_cli(args), 0);
  EXPECT_TRUE(fs::exists(out / "run.json"));
  const auto before = fs::last_write_time(out / "run.json");
  EXPECT_EQ(run_cli(args), 2);
  EXPECT_EQ(fs::last_write_time(out / "run.json"), before);
  EXPECT_EQ(run_cli(args + " --overwrite"), 0);
  try {
    prepare_output_directory(out, false);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("holds an earlier run"), std::string::npos);
  }
  fs::remove_all(out);
}

TEST(Cli, BlowUpStopsWithBodyTimeAndSuggestedStep) {
  // dt above the stability limit 2 sqrt(m/k) of a wall contact: the bounce on the floor diverges.
  const fs::path out = fresh_dir("blowup");
  EXPECT_EQ(run_cli(kDesign1 +
                    " --quiet --set fill.mass=0.3 --set time.dt=7e-4 --set time.allow_coarse_step=true"
                    " --end-time 2 --out " +
                    out.string()),
            3);
  EXPECT_TRUE(fs::exists(out / "particles_000000.vtu"));
  std::ifstream in(out / "run.json");
  std::stringstream json;
  json << in.rdbuf();
  EXPECT_NE(json.str().find("\"status\": \"failed\""), std::string::npos);
  EXPECT_TRUE(std::regex_search(json.str(), std::regex("body [0-9]+ at t = [0-9.e-]+ s.*try time.dt = ")))
      << json.str();
  fs::remove_all(out);
}

}  // namespace
}  // namespace polydem
