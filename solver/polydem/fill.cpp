#include "polydem/fill.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "polydem/error.hpp"
#include "polydem/geometry.hpp"
#include "polydem/random.hpp"

namespace polydem {

namespace {

// The lattice sites inside the hopper, bottom layer first (ordered by layer, then y, then x).
std::vector<Vec3> lattice_sites(const FillSpec& spec, double r, double keep_out,
                                const std::vector<HalfSpace>& interior, const std::vector<Wall>& walls,
                                const std::string& mass_key) {
  const double spacing = spec.spacing_factor * 2.0 * r;  // nearest-neighbour distance
  const bool fcc = spec.lattice == FillLattice::kFcc;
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
  for (int k = 0; k <= nz; ++k) {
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
  return sites;
}

// Volume of the hopper interior below height z, for interiors bounded by planes whose normals lie in the
// x-z or y-z plane (the box and the pyramid of hopper_geometry): each horizontal section is a rectangle.
// Returns a negative value for other interiors, where the check using it is skipped.
double interior_volume_below(const std::vector<HalfSpace>& interior, double z_low, double z) {
  for (const HalfSpace& h : interior) {
    if (h.normal.x() != 0.0 && h.normal.y() != 0.0) return -1.0;
  }
  const int slices = 400;
  const double dz = (z - z_low) / slices;
  double volume = 0.0;
  for (int k = 0; k < slices; ++k) {
    const double zk = z_low + (k + 0.5) * dz;
    Vec3 lo = Vec3::Constant(-std::numeric_limits<double>::infinity()), hi = -lo;
    for (const HalfSpace& h : interior) {
      // n_x x + n_y y + n_z z <= offset, with one of n_x, n_y zero.
      for (int axis = 0; axis < 2; ++axis) {
        const double n = h.normal[axis];
        const double bound = (h.offset - h.normal.z() * zk) / n;
        if (n > 0.0) hi[axis] = std::min(hi[axis], bound);
        if (n < 0.0) lo[axis] = std::max(lo[axis], bound);
      }
    }
    if (!lo.head<2>().allFinite() || !hi.head<2>().allFinite()) return -1.0;
    volume += std::max(0.0, hi.x() - lo.x()) * std::max(0.0, hi.y() - lo.y()) * dz;
  }
  return volume;
}

// No random packing of convex bodies that settle under gravity reaches this solid fraction (spheres reach
// 0.64, cubes about 0.67); a fill that would need more to sink below the insertion region cannot finish.
constexpr double kMaxSolidFraction = 0.74;

class BodyMaker {
 public:
  BodyMaker(const ShapeTemplate& shape, int template_index, double max_shift, std::uint64_t seed)
      : shape_(shape), template_index_(template_index), max_shift_(max_shift), rng_(seed) {}

  BodyInit at(const Vec3& site) {
    BodyInit b;
    b.template_index = template_index_;
    // In a fixed order (three_draws): every recorded fill and hash was made in it.
    b.position = site + three_draws<Vec3>([&] { return rng_.uniform(-max_shift_, max_shift_); });
    if (!shape_.rotation_free) {
      // Uniformly random orientation (Shoemake, Graphics Gems III, 1992): a poured fill has no
      // preferred orientation. Drawn only for shapes whose orientation matters.
      const double u1 = rng_.uniform(), u2 = 2.0 * kPi * rng_.uniform(), u3 = 2.0 * kPi * rng_.uniform();
      const double a = std::sqrt(1.0 - u1), c = std::sqrt(u1);
      b.orientation =
          Quat(a * std::sin(u2), a * std::cos(u2), c * std::sin(u3), c * std::cos(u3)).normalized();
    }
    return b;
  }

 private:
  const ShapeTemplate& shape_;
  int template_index_;
  double max_shift_;
  SplitMix64 rng_;
};

}  // namespace

double bed_depth_estimate(const std::vector<HalfSpace>& interior, double z_low, double solid_volume,
                          double solid_fraction) {
  const double wanted = solid_volume / solid_fraction;
  double lo = z_low, hi = z_low + 1.0;
  for (int k = 0; k < 60 && interior_volume_below(interior, z_low, hi) < wanted; ++k) {
    if (interior_volume_below(interior, z_low, hi) < 0.0) return std::numeric_limits<double>::quiet_NaN();
    hi = z_low + 2.0 * (hi - z_low);
  }
  for (int k = 0; k < 40; ++k) {  // bisection to 1e-12 of the bracket
    const double mid = 0.5 * (lo + hi);
    (interior_volume_below(interior, z_low, mid) < wanted ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi) - z_low;
}

std::size_t FillPlan::body_count() const {
  std::size_t n = initial.size();
  for (const InsertionBatch& b : batches) n += b.bodies.size();
  return n;
}

FillPlan fill_hopper(const FillSpec& spec, const ShapeTemplate& shape, int template_index,
                     const std::vector<HalfSpace>& interior, const std::vector<Wall>& walls,
                     const std::string& mass_key) {
  const long long wanted = std::llround(spec.mass / shape.mass);
  if (wanted < 1)
    throw InputError(mass_key + ": fill mass is less than one body (" + std::to_string(shape.mass) + " kg)");
  const double r = shape.bounding_radius;
  const double spacing = spec.spacing_factor * 2.0 * r;
  const bool fcc = spec.lattice == FillLattice::kFcc;
  // Per-axis shift bound so that two neighbours (along an axis for the cubic lattice, along a face
  // diagonal for fcc) cannot close the free gap spacing - 2r.
  const double max_shift = 0.5 * spec.jitter * (spacing - 2.0 * r) / (fcc ? std::sqrt(2.0) : 1.0);
  const double keep_out = r + max_shift + spec.clearance;
  const std::vector<Vec3> sites = lattice_sites(spec, r, keep_out, interior, walls, mass_key);

  FillPlan plan;
  BodyMaker make(shape, template_index, max_shift, spec.seed);
  const std::size_t on_lattice = std::min<std::size_t>(sites.size(), static_cast<std::size_t>(wanted));
  for (std::size_t n = 0; n < on_lattice; ++n) plan.initial.push_back(make.at(sites[n]));
  long long left = wanted - static_cast<long long>(on_lattice);
  if (left == 0) return plan;

  std::ostringstream msg;
  msg << mass_key << ": " << spec.mass << " kg needs " << wanted << " bodies but the "
      << (fcc ? "fcc" : "cubic") << " lattice (spacing " << spacing << " m) holds only " << sites.size()
      << " inside the hopper";
  if (!spec.pour)
    throw InputError(msg.str() +
                     "; set fill.pour = auto, lower the fill mass, raise hopper.height or lower "
                     "fill.spacing_factor");
  // The insertion region: the sites in the top pour_height of the lattice, bottom first. A batch may enter
  // once every body is clear of the lowest place one of its bodies can reach.
  // At most the top half of the lattice, so the region lies above a bed that has compacted at all.
  const double top = sites.empty() ? 0.0 : sites.back().z();
  const double height = std::min(spec.pour_height, 0.5 * (top - (sites.empty() ? 0.0 : sites.front().z())));
  std::vector<Vec3> region;
  for (const Vec3& s : sites) {
    if (s.z() >= top - height) region.push_back(s);
  }
  if (region.empty() || sites.empty())
    throw InputError(msg.str() + " and no site lies in the top fill.pour_height = " +
                     std::to_string(spec.pour_height) + " m to pour the rest into");
  double lowest = std::numeric_limits<double>::infinity();
  for (const Vec3& s : region) lowest = std::min(lowest, s.z());
  const double clear_below = lowest - max_shift - r - spec.clearance;
  // The bodies that must lie below clear_below before the last batch enters.
  const long long last_batch = (left - 1) % static_cast<long long>(region.size()) + 1;
  const double solid = static_cast<double>(wanted - last_batch) * shape.mass / shape.density;
  const double room = interior_volume_below(interior, sites.front().z() - keep_out, clear_below);
  if (room >= 0.0 && solid > kMaxSolidFraction * room) {
    std::ostringstream why;
    why << msg.str() << ", and the " << wanted - last_batch
        << " bodies that must be in before the last batch of a pour would not fit below its insertion region "
           "(z = "
        << clear_below << " m) even at a solid fraction of " << kMaxSolidFraction
        << "; lower the fill mass or raise hopper.height";
    throw InputError(why.str());
  }
  while (left > 0) {
    InsertionBatch batch;
    batch.clear_below = clear_below;
    for (std::size_t n = 0; n < region.size() && left > 0; ++n, --left)
      batch.bodies.push_back(make.at(region[n]));
    plan.batches.push_back(std::move(batch));
  }
  return plan;
}

}  // namespace polydem
