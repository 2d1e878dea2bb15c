// Flags contacts that overlap by more than a fraction of the smaller radius: with a time step that is
// too coarse, or a stiffness too low for the load, bodies sink into each other and the run is no longer
// physics. The guard keeps the smallest offending index, which does not depend on thread scheduling.
#pragma once

#include <atomic>
#include <cstdint>
#include <limits>

namespace polydem {

// Contacts deeper than this fraction of the smaller radius stop the run.
inline constexpr double kMaxOverlapFraction = 0.25;

class OverlapGuard {
 public:
  static constexpr std::uint64_t kNone = std::numeric_limits<std::uint64_t>::max();
  explicit OverlapGuard(double max_fraction = kMaxOverlapFraction) : max_fraction_(max_fraction) {}
  double max_fraction() const { return max_fraction_; }
  void report(std::uint64_t index) {
    std::uint64_t seen = first_.load(std::memory_order_relaxed);
    while (index < seen && !first_.compare_exchange_weak(seen, index, std::memory_order_relaxed)) {
    }
  }
  std::uint64_t first() const { return first_.load(std::memory_order_relaxed); }

 private:
  double max_fraction_;
  std::atomic<std::uint64_t> first_{kNone};
};

}  // namespace polydem
