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
  const double spacing = spec.spacing_factor * 2.0 * r;  // nearest-neighbour distance
  const bool fcc = spec.lattice == FillLattice::kFcc;
  // Per-axis shift bound so that two neighbours (along an axis for the cubic lattice, along a face
  // diagonal for fcc) cannot close the free gap spacing - 2r.
  const double max_shift = 0.5 * spec.jitter * (spacing - 2.0 * r) / (fcc ? std::sqrt(2.0) : 1.0);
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

  // Grid step: the cubic lattice has its sites on a grid of `spacing`; fcc on the points of a grid of
  // spacing / sqrt(2) whose index sum is even (nearest neighbours along face diagonals, 41 % denser).
  const double step = fcc ? spacing / std::sqrt(2.0) : spacing;
  std::vector<Vec3> sites;
  const int nx = static_cast<int>(std::floor((hi.x() - lo.x() - 2.0 * keep_out) / step));
  const int ny = static_cast<int>(std::floor((hi.y() - lo.y() - 2.0 * keep_out) / step));
  const int nz = static_cast<int>(std::floor((hi.z() - lo.z()) / step));
  for (int k = 0; k <= nz && static_cast<long long>(sites.size()) < wanted; ++k) {
    for (int j = 0; j <= ny; ++j) {
      for (int i = 0; i <= nx; ++i) {
        if (fcc && (i + j + k) % 2 != 0) continue;
        // Centre the lattice in x and y so the bed is symmetric about the orifice.
        const Vec3 p(lo.x() + 0.5 * (hi.x() - lo.x() - nx * step) + i * step,
                     lo.y() + 0.5 * (hi.y() - lo.y() - ny * step) + j * step, lo.z() + keep_out + k * step);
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
    msg << mass_key << ": " << spec.mass << " kg needs " << wanted << " bodies but the "
        << (fcc ? "fcc" : "cubic") << " lattice (spacing " << spacing << " m) holds only " << sites.size()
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
    if (!shape.rotation_free) {
      // Uniformly random orientation (Shoemake, Graphics Gems III, 1992): a poured fill has no
      // preferred orientation. Drawn only for shapes whose orientation matters.
      const double u1 = rng.uniform(), u2 = 2.0 * kPi * rng.uniform(), u3 = 2.0 * kPi * rng.uniform();
      const double a = std::sqrt(1.0 - u1), c = std::sqrt(u1);
      b.orientation =
          Quat(a * std::sin(u2), a * std::cos(u2), c * std::sin(u3), c * std::cos(u3)).normalized();
    }
    bodies.push_back(b);
  }
  return bodies;
}

}  // namespace polydem
