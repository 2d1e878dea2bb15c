#include "polydem/parallel.hpp"

#include <tbb/info.h>

namespace polydem {

Parallelism::Parallelism(int threads) {
  threads_ = threads > 0 ? threads : static_cast<int>(tbb::info::default_concurrency());
  if (threads_ > 1)
    control_ = std::make_shared<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                     static_cast<std::size_t>(threads_));
}

}  // namespace polydem
