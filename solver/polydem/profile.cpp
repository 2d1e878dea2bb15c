#include "polydem/profile.hpp"

#include <cstdio>
#include <utility>
#include <vector>

namespace polydem {

namespace {

std::vector<std::pair<const char*, double>> fields(const StageProfile& p) {
  return {{"kick_drift", p.kick_drift},
          {"walls", p.walls},
          {"elements", p.elements},
          {"sink", p.sink},
          {"neighbours", p.neighbours},
          {"sphere_sphere", p.sphere_sphere},
          {"multi_sphere", p.multi_sphere},
          {"polyhedron", p.polyhedron},
          {"sphere_polyhedron", p.sphere_polyhedron},
          {"sphere_wall", p.sphere_wall},
          {"polyhedron_wall", p.polyhedron_wall},
          {"gather", p.gather},
          {"kick", p.kick},
          {"probe", p.probe},
          {"output", p.output},
          {"sleep", p.sleep}};
}

}  // namespace

std::string StageProfile::table() const {
  std::string out;
  const double sum = total();
  char line[128];
  for (const auto& [name, seconds] : fields(*this)) {
    std::snprintf(line, sizeof line, "  %-17s %9.3f s %6.1f %%\n", name, seconds,
                  sum > 0.0 ? 100.0 * seconds / sum : 0.0);
    out += line;
  }
  std::snprintf(line, sizeof line, "  %-17s %9.3f s  (%lld neighbour rebuilds)\n", "total", sum,
                neighbour_rebuilds);
  out += line;
  return out;
}

std::string StageProfile::json() const {
  std::string out = "{";
  char item[160];
  for (const auto& [name, seconds] : fields(*this)) {
    std::snprintf(item, sizeof item, "\"%s\": %.6f, ", name, seconds);
    out += item;
  }
  std::snprintf(item, sizeof item, "\"neighbour_rebuilds\": %lld, ", neighbour_rebuilds);
  out += item;
  std::snprintf(item, sizeof item,
                "\"body_steps\": %lld, \"asleep_body_steps\": %lld, \"posed_polyhedron_steps\": %lld}",
                body_steps, asleep_body_steps, posed_polyhedron_steps);
  return out + item;
}

}  // namespace polydem
