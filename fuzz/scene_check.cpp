#include "scene_check.hpp"

#include <cmath>

#include "fuzz_input.hpp"

#ifndef POLYDEM_SOURCE_DIR
#error "POLYDEM_SOURCE_DIR must name the source tree (fuzz/CMakeLists.txt sets it)"
#endif

namespace polydem::fuzz {

namespace {

bool positive(double x) {
  return std::isfinite(x) && x > 0.0;
}

}  // namespace

const std::filesystem::path& provide_scene_meshes() {
  static const std::filesystem::path scene = [] {
    namespace fs = std::filesystem;
    const fs::path source(POLYDEM_SOURCE_DIR);
    const fs::path meshes = scratch_directory() / "meshes";
    fs::create_directories(meshes);
    for (const auto& entry : fs::directory_iterator(source / "fuzz" / "scene_meshes"))
      fs::copy_file(entry.path(), meshes / entry.path().filename(), fs::copy_options::overwrite_existing);
    const fs::path copy = scratch_directory() / "hoppers" / "design1.cfg";
    fs::create_directories(copy.parent_path());
    fs::copy_file(source / "hoppers" / "design1.cfg", copy, fs::copy_options::overwrite_existing);
    return copy;
  }();
  return scene;
}

void check_scene(const Scene& scene) {
  fuzz_check(positive(scene.time_step), "time step not positive");
  fuzz_check(positive(scene.end_time), "end time not positive");
  fuzz_check(positive(scene.output.frame_interval) && scene.output.frame_interval >= scene.time_step,
             "frame interval below the time step");
  fuzz_check(positive(scene.output.mass_interval) && scene.output.mass_interval >= scene.time_step,
             "mass interval below the time step");
  fuzz_check(scene.gravity.allFinite(), "gravity not finite");
  fuzz_check(positive(scene.skin), "skin not positive");
  fuzz_check(!scene.templates.empty(), "no templates");
  for (const ShapeTemplate& t : scene.templates) {
    fuzz_check(positive(t.mass) && positive(t.bounding_radius) && positive(t.density),
               "template " + t.name + ": mass, bounding radius or density not positive");
    fuzz_check(t.principal_inertia.allFinite() && t.principal_inertia.minCoeff() > 0.0,
               "template " + t.name + ": inertia not positive");
    fuzz_check(t.sphere_centers.size() == t.sphere_radii.size(), "template " + t.name + ": sphere arrays");
  }
  for (const BodyInit& b : scene.bodies) {
    fuzz_check(b.template_index >= 0 && b.template_index < static_cast<int>(scene.templates.size()),
               "body template index out of range");
    fuzz_check(b.position.allFinite() && b.velocity.allFinite() && b.angular_velocity.allFinite() &&
                   b.orientation.coeffs().allFinite(),
               "body pose not finite");
  }
}

}  // namespace polydem::fuzz
