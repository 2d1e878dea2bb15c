// The one place the engine touches oneTBB. Loops given to parallel_for must write only to slots owned by
// their index, so results never depend on the thread count or on how the range is split.
//
// The body receives a range [begin, end) and runs the loop itself: a per-index callback is too large
// for GCC to inline, and the call per element (with its register spills and reloads) cost a third of the
// sphere-sphere kernel.
#pragma once

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <cstddef>
#include <memory>

namespace polydem {

class Parallelism {
 public:
  // threads = 0 uses every core; 1 runs loops inline with no TBB involvement.
  explicit Parallelism(int threads);
  int threads() const { return threads_; }

  // Calls body(begin, end) on disjoint ranges covering [0, n).
  template <class Body>
  void parallel_for(std::size_t n, std::size_t grain, const Body& body) const {
    if (n == 0) return;
    if (threads_ == 1 || n <= grain) {
      body(std::size_t{0}, n);
      return;
    }
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, grain),
                      [&](const tbb::blocked_range<std::size_t>& r) { body(r.begin(), r.end()); });
  }

 private:
  int threads_;
  std::shared_ptr<tbb::global_control> control_;
};

}  // namespace polydem
