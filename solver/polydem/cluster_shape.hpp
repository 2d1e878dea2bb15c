// Multi-sphere ("cluster") particle templates, the paper's section 2.2: a rigid body made of overlapping
// sub-spheres whose positions follow the master particle through eqs. 1-2. This file holds the template
// side only: the .clu file format, the mass properties of the union of the sub-spheres and the
// principal-axes body frame. The generator that inscribes N spheres into a convex mesh is a tool
// (tools/sphere_fit.hpp, tools/make_clusters.cpp).
//
// Why the union and not the sum: sub-spheres overlap, so summing 4/3 pi r^3 counts the overlaps several
// times. For CLS1 that would overstate the mass sevenfold and, through the 15 kg fill (the same mass
// for every shape in the paper's runs), change the particle count. The union has no closed form for more than
// two spheres, so it is integrated on an adaptive octree whose error is bounded rigorously:
//
//   Every octree box is tested exactly against each sphere (nearest and farthest box point). A box inside
//   one sphere is inside the union; a box that meets no sphere is outside; the rest are subdivided down to
//   a depth D. A leaf crossed by one sphere surface holds exactly ball ∩ box, whose volume lies between two
//   plane cuts of the box (the gap is the sagitta, ~h^2 / 2r); a leaf crossed by several surfaces (near
//   the creases of the union) is counted at one half. On each boundary leaf L the estimated measure then
//   differs from the true one by a signed measure nu with |nu(L)| <= net_L and |nu|(L) <= total_L (both
//   computed per leaf). With rho_L the leaf's half diagonal, y_L = p_L - g_est and V_in <= V the volume of
//   the inside boxes:
//     |V - V_est|         <= E  = sum net_L
//     |g - g_est|         <= I1 / V_in,         I1 = sum |y_L| net_L + rho_L total_L
//     ||J - J_est||_2     <= I2 + I1^2 / V_in,  I2 = sum |y_L|^2 net_L + 2 rho_L (2 |y_L| + rho_L) total_L
//   (J is the second-moment tensor about the centroid; the last term is the parallel-axis shift between the
//   estimated and true centroid; ||S(v)||_2 = |v|^2 for S(v) = |v|^2 I - v v^T.) By Weyl's inequality each
//   principal moment is within the tensor bound. D is the smallest depth at which E <= tolerance * V_in,
//   so the relative volume error is at most the tolerance; the bound falls about fourfold per level. One
//   sphere is handled in closed form (no error). Against the exact union of two balls the actual error is
//   about a quarter of E (tests/solver/cluster_shape_test.cpp).
#pragma once

#include <array>
#include <iosfwd>
#include <string>
#include <vector>

#include "polydem/types.hpp"

namespace polydem {

struct SubSphere {
  Vec3 centre = Vec3::Zero();  // m
  double radius = 0.0;         // m
};

// A template as written in a .clu file, in the file's own frame (see meshes/README.md, "Clusters").
struct ClusterFile {
  std::vector<SubSphere> spheres;
  double bounding_radius = 0.0;  // m, about the file origin; 0 when the file states none
};

// Parses .clu text. Throws InputError "label:line: reason" for unparsable or non-finite numbers, a
// non-positive radius, a sub-sphere reaching beyond the stated bounding radius, a misplaced or repeated
// bounding_radius line, and "label: reason" for a file without sub-spheres.
ClusterFile parse_cluster_file(std::istream& in, const std::string& label);
ClusterFile read_cluster_file(const std::string& path);

// Writes the .clu text that parse_cluster_file reads back; `comment` lines are prefixed with '#'.
// Ten significant digits: well below a nanometre for millimetre-sized clusters.
std::string format_cluster_file(const ClusterFile& file, const std::vector<std::string>& comment);

// Relative volume error bound used when a template is loaded.
inline constexpr double kDefaultUnionVolumeTolerance = 1e-3;

// Geometric properties of the union of the spheres, per unit density, with rigorous error bounds.
struct UnionMassProperties {
  double volume = 0.0;                // m^3
  Vec3 centroid = Vec3::Zero();       // m, in the frame of the given spheres
  Mat3 second_moment = Mat3::Zero();  // m^5, integral of |x-g|^2 I - (x-g)(x-g)^T about centroid
  double volume_bound = 0.0;          // m^3, |volume - exact| <= volume_bound
  double centroid_bound = 0.0;        // m, |centroid - exact| <= centroid_bound
  double second_moment_bound = 0.0;   // m^5, spectral norm of the tensor error
  int octree_depth = 0;               // 0: closed form
  long long boundary_leaves = 0;
};

// Throws InputError (naming `label`) for no spheres, a non-positive or non-finite radius or centre, or a
// tolerance outside (0, 1). The octree is refined until the volume bound meets `relative_volume_tolerance`.
UnionMassProperties union_mass_properties(const std::vector<SubSphere>& spheres,
                                          double relative_volume_tolerance, const std::string& label);

// A validated cluster template in its body frame: origin at the centre of mass of the union, axes along
// its principal axes (moments ascending), so the body-frame inertia tensor is diagonal.
class ClusterShape {
 public:
  // `spheres` may be in any frame; `label` names the source in error messages and the summary.
  ClusterShape(const std::vector<SubSphere>& spheres, std::string label,
               double relative_volume_tolerance = kDefaultUnionVolumeTolerance);
  static ClusterShape load(const std::string& path,
                           double relative_volume_tolerance = kDefaultUnionVolumeTolerance);

  const std::string& label() const { return label_; }
  const std::vector<SubSphere>& spheres() const { return spheres_; }          // body frame
  double bounding_radius() const { return bounding_radius_; }                 // m, max |c| + r about the COM
  double volume() const { return properties_.volume; }                        // m^3, of the union
  double mass(double density) const { return density * properties_.volume; }  // kg, density in kg/m^3
  // Principal moments of inertia (kg m^2), ascending; the body-frame tensor is diag(principal_inertia)
  // within the tensor bound. When the three agree within that bound the input axes are kept and these are
  // the tensor's diagonal in them (then not necessarily ascending).
  Vec3 principal_inertia(double density) const { return density * principal_moments_; }
  // The input frame seen from the body frame: x_input = axes() * x_body + centre_of_mass().
  const Mat3& axes() const { return axes_; }
  const Vec3& centre_of_mass() const { return properties_.centroid; }
  // Integration result in the input frame, with its error bounds.
  const UnionMassProperties& union_properties() const { return properties_; }

  // One line for the log when a template loads: counts, volume and mass with bounds, inertia, radius.
  std::string summary(double density) const;

 private:
  std::string label_;
  std::vector<SubSphere> spheres_;
  UnionMassProperties properties_;
  Vec3 principal_moments_ = Vec3::Zero();  // m^5 (per unit density)
  Mat3 axes_ = Mat3::Identity();
  double bounding_radius_ = 0.0;
};

}  // namespace polydem
