// The assembler: turns the contact points a kernel emits into the force and moment on the two bodies of
// a contact. It is the one place that does, for every pair kind,
//   - the spring look-up (by the point's key, or the pair's single spring),
//   - the contact law at each point (contact_law.hpp),
//   - the torques: lever x force about each body's centre of mass,
//   - the combination of several points: their sum, their mean (Hoehner et al. 2012, eqs. 3-4 and 7-8:
//     divide by the number of points), or a weighted mean (polyhedron patches, polyhedron_patch.hpp),
//   - the slot write.
// A contact's points come in groups, one rule per group, and the groups add: a body pair is one group; a
// cluster's touches with the walls are one group per wall (the mean per wall, as for pairs); a polyhedron's
// wall contacts one group per wall facet.
//
// Arithmetic, kept exact where it matters: the first term of a sum is copied rather than added to zero
// (so a single point gives bitwise the law's value); a mean divides once per group after the sum; a
// weighted mean scales each point by w / total before it is added, and a group's scale (the point count,
// for particles.multi_contact = sum) multiplies the group after the sum.
//
// Everything is a template on the law and inlined into the kernels: no call per point.
#pragma once

#include <cstdint>

#include "polydem/contact_law.hpp"
#include "polydem/contact_store.hpp"
#include "polydem/pair_kernel.hpp"
#include "polydem/types.hpp"

namespace polydem {

// One contact point as a kernel emits it: geometry, kinematics and which spring it carries.
struct ForcePoint {
  Vec3 normal;             // unit, from body A to body B
  double overlap;          // m, > 0
  Vec3 relative_velocity;  // m/s, of B's material minus A's at the point (relative_velocity below)
  Vec3 lever_a;            // m, from A's centre of mass to where the force acts on A
  Vec3 lever_b;            // m, likewise for B
  double radius;           // m, effective radius of curvature R* (laws that need it)
  double weight = 1.0;     // share in a weighted mean, >= 0
  std::uint64_t key = 0;   // of the point's spring (keyed springs)
};

// The velocity of B's material minus A's at a point with levers l_a, l_b from their centres of mass.
inline Vec3 relative_velocity(const Vec3& v_a, const Vec3& w_a, const Vec3& l_a, const Vec3& v_b,
                              const Vec3& w_b, const Vec3& l_b) {
  return v_b + w_b.cross(l_b) - v_a - w_a.cross(l_a);
}

enum class GroupRule {
  kSum,           // the point forces and moments add
  kMean,          // their sum divided by the number of points
  kWeightedMean,  // sum of force * weight / total weight
};

// Spring access: the single spring of a pair (sphere-sphere) ...
struct OneSpring {
  Vec3* spring;
  Vec3 load(std::uint64_t) const { return *spring; }
  void store(std::uint64_t, const Vec3& s) const { *spring = s; }
};
// ... or springs looked up by key in last step's list and appended to this step's.
struct KeyedSprings {
  const PointSpring* old;
  std::size_t count;
  PointSprings* fresh;
  Vec3 load(std::uint64_t key) const { return find_spring(old, count, key); }
  void store(std::uint64_t key, const Vec3& s) const { fresh->push_back(PointSpring{key, s}); }
};

// ... or, when a kernel visits its points in increasing key order every step (the cluster kernel), looked
// up by a cursor that only moves forward through last step's list, which was written in that order: one
// comparison per point instead of a scan of the list. Finds what find_spring finds (keys are unique).
struct OrderedSprings {
  mutable const PointSpring* old;  // the cursor
  const PointSpring* old_end;
  PointSprings* fresh;
  Vec3 load(std::uint64_t key) const {
    while (old != old_end && old->key < key) ++old;
    return old != old_end && old->key == key ? old->spring : Vec3::Zero();
  }
  void store(std::uint64_t key, const Vec3& s) const { fresh->push_back(PointSpring{key, s}); }
};

template <class Law>
class ContactAssembler {
 public:
  using Coefficients = typename Law::Coefficients;
  ContactAssembler(const Coefficients& c, double dt) : c_(c), dt_(dt) {}

  // total_weight: the sum of the group's weights (kWeightedMean); scale multiplies the group's result.
  void begin_group(GroupRule rule, double total_weight = 1.0, double scale = 1.0) {
    rule_ = rule, total_weight_ = total_weight, scale_ = scale, group_points_ = 0;
  }

  // The law at one point, with its spring from `springs`, which receives the updated spring.
  template <class Springs>
  void add(const ForcePoint& p, const Springs& springs) {
    Vec3 spring = springs.load(p.key);
    Vec3 f;
    Law::force(c_, ContactKinematics{p.normal.data(), p.overlap, p.relative_velocity.data(), p.radius},
               spring.data(), dt_, f.data());
    springs.store(p.key, spring);
    ++points_;
    if (rule_ == GroupRule::kWeightedMean) {
      if (p.weight == 0.0) return;
      f *= p.weight / total_weight_;
    }
    const Vec3 ta = p.lever_a.cross(-f), tb = p.lever_b.cross(f);
    accumulate(group_force_, f, group_points_ == 0);
    accumulate(group_torque_a_, ta, group_points_ == 0);
    accumulate(group_torque_b_, tb, group_points_ == 0);
    ++group_points_;
  }

  void end_group() {
    if (group_points_ == 0) return;
    if (rule_ == GroupRule::kMean && group_points_ > 1) {
      const double inv = 1.0 / group_points_;
      group_force_ *= inv, group_torque_a_ *= inv, group_torque_b_ *= inv;
    }
    if (scale_ != 1.0) group_force_ *= scale_, group_torque_a_ *= scale_, group_torque_b_ *= scale_;
    accumulate(force_, group_force_, groups_ == 0);
    accumulate(torque_a_, group_torque_a_, groups_ == 0);
    accumulate(torque_b_, group_torque_b_, groups_ == 0);
    ++groups_;
  }

  int points() const { return points_; }  // evaluated so far, over all groups
  BodyContribution on_a() const {
    return groups_ == 0 ? BodyContribution{Vec3::Zero(), Vec3::Zero()} : BodyContribution{-force_, torque_a_};
  }
  BodyContribution on_b() const {
    return groups_ == 0 ? BodyContribution{Vec3::Zero(), Vec3::Zero()} : BodyContribution{force_, torque_b_};
  }
  // Pair p's slots (KernelOutput); `swapped`: the kernel's A is the pair's body b.
  void write_pair(BodyContribution* slots, std::size_t p, bool swapped = false) const {
    slots[2 * p] = swapped ? on_b() : on_a();
    slots[2 * p + 1] = swapped ? on_a() : on_b();
  }

 private:
  static void accumulate(Vec3& sum, const Vec3& v, bool first) {
    if (first) {
      sum = v;
    } else {
      sum += v;
    }
  }

  const Coefficients& c_;
  double dt_;
  GroupRule rule_ = GroupRule::kSum;
  double total_weight_ = 1.0, scale_ = 1.0;
  int group_points_ = 0, points_ = 0, groups_ = 0;
  // Force on B, torques on A and B. The first point or group assigns them (accumulate), so the zeros
  // are never read: they only spare GCC's -Wmaybe-uninitialized, which cannot see that.
  Vec3 group_force_ = Vec3::Zero(), group_torque_a_ = Vec3::Zero(), group_torque_b_ = Vec3::Zero();
  Vec3 force_ = Vec3::Zero(), torque_a_ = Vec3::Zero(), torque_b_ = Vec3::Zero();
};

// Writes an empty contact (the bodies are apart) into pair p's slots.
inline void write_apart(BodyContribution* slots, std::size_t p) {
  slots[2 * p] = BodyContribution{Vec3::Zero(), Vec3::Zero()};
  slots[2 * p + 1] = BodyContribution{Vec3::Zero(), Vec3::Zero()};
}

}  // namespace polydem
