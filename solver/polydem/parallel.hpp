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

#include <algorithm>
#include <cstddef>
#include <memory>
#include <thread>
#include <vector>

// ThreadSanitizer sees only instrumented code, and Debian's libtbb is not: the hand-off of a range to a
// worker (task spawn and steal) and the wait for it happen inside the library, so TSan reports TBB's own
// task objects and every value a loop body reads from its caller as races. Under TSan (the tsan preset)
// parallel_for therefore runs its chunks on std::threads it starts and joins, which TSan understands; what
// it checks is what matters here, that concurrent bodies write only their own slots.
#if defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define POLYDEM_FORK_JOIN_THREADS 1
#endif
#endif
#if defined(__SANITIZE_THREAD__)
#define POLYDEM_FORK_JOIN_THREADS 1
#endif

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
#ifdef POLYDEM_FORK_JOIN_THREADS
    const std::size_t workers =
        threads_ > 0 ? static_cast<std::size_t>(threads_) : std::max(1u, std::thread::hardware_concurrency());
    const std::size_t chunks = std::min(workers, (n + grain - 1) / grain);
    std::vector<std::thread> started;
    for (std::size_t c = 1; c < chunks; ++c)
      started.emplace_back([&body, c, chunks, n] { body(n * c / chunks, n * (c + 1) / chunks); });
    body(std::size_t{0}, n / chunks);
    for (std::thread& t : started) t.join();
#else
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, grain),
                      [&](const tbb::blocked_range<std::size_t>& r) { body(r.begin(), r.end()); });
#endif
  }

 private:
  int threads_;
  std::shared_ptr<tbb::global_control> control_;
};

}  // namespace polydem
