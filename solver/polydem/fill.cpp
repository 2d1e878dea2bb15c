#include "polydem/fill.hpp"

#include <cmath>
#include <limits>
#include <sstream>

#include "polydem/error.hpp"
#include "polydem/geometry.hpp"
#include "polydem/random.hpp"

namespace polydem {

std::vector<BodyInit> fill_lattice(const FillSpec& spec, const ShapeTemplate& shape, int template_index,
                                   const std::vector<HalfSpace>& interior, const std::vector<Wall>& walls,
                                   const std::string& mass_key) {
  const long long wanted = std::llround(spec.mass / shape.mass);
  if (wanted < 1)
    throw InputError(mass_key + ": fill mass is less than one body (" + std::to_string(shape.mass) + " kg)");
  const double r = shape.bounding_radius;
  const double spacing = spec.spacing_factor * 2.0 * r;
  const double max_shift = 0.5 * spec.jitter * (spacing - 2.0 * r);
  const double keep_out = r + max_shift + spec.clearance;

  // Bounding box of the interior from the axis-aligned half-spaces.
  Vec3 lo = Vec3::Constant(-std::numeric_limits<double>::infinity());
  Vec3 hi = -lo;
  for (const HalfSpace& h : interior) {
    for (int k = 0; k < 3; ++k) {
      if (h.normal[k] == 1.0) hi[k] = std::min(hi[k], h.offset);
      if (h.normal[k] == -1.0) lo[k] = std::max(lo[k], -h.offset);
    }
  }
  if (!lo.allFinite() || !hi.allFinite()) throw InputError(mass_key + ": fill region is unbounded");

  std::vector<Vec3> sites;
  const int nx = static_cast<int>(std::floor((hi.x() - lo.x()) / spacing));
  const int ny = static_cast<int>(std::floor((hi.y() - lo.y()) / spacing));
  const int nz = static_cast<int>(std::floor((hi.z() - lo.z()) / spacing));
  for (int k = 0; k <= nz && static_cast<long long>(sites.size()) < wanted; ++k) {
    for (int j = 0; j <= ny; ++j) {
      for (int i = 0; i <= nx; ++i) {
        // Centre the lattice in x and y so the bed is symmetric about the orifice.
        const Vec3 p(lo.x() + 0.5 * (hi.x() - lo.x() - nx * spacing) + i * spacing,
                     lo.y() + 0.5 * (hi.y() - lo.y() - ny * spacing) + j * spacing,
                     lo.z() + keep_out + k * spacing);
        bool inside = true;
        for (const HalfSpace& h : interior) inside = inside && h.signed_distance(p) <= -keep_out;
        for (const Wall& w : walls) {
          for (std::size_t t = 0; inside && t < w.triangles.size(); ++t) {
            const auto& tri = w.triangles[t];
            const Vec3 q =
                closest_point_on_triangle(p, w.vertices[tri[0]], w.vertices[tri[1]], w.vertices[tri[2]])
                    .point;
            inside = (p - q).norm() > keep_out;
          }
        }
        if (inside) sites.push_back(p);
      }
    }
  }
  if (static_cast<long long>(sites.size()) < wanted) {
    std::ostringstream msg;
    msg << mass_key << ": " << spec.mass << " kg needs " << wanted << " bodies but the lattice (spacing "
        << spacing << " m) holds only " << sites.size()
        << " inside the hopper; lower the fill mass, raise hopper.height or lower fill.spacing_factor";
    throw InputError(msg.str());
  }

  SplitMix64 rng(spec.seed);
  std::vector<BodyInit> bodies;
  bodies.reserve(wanted);
  for (long long n = 0; n < wanted; ++n) {
    BodyInit b;
    b.template_index = template_index;
    b.position = sites[n] + Vec3(rng.uniform(-max_shift, max_shift), rng.uniform(-max_shift, max_shift),
                                 rng.uniform(-max_shift, max_shift));
    bodies.push_back(b);
  }
  return bodies;
}

}  // namespace polydem
