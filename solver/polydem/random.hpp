// A small, fully specified random generator (SplitMix64, Steele et al. 2014) so that a seed gives the
// same fill on every platform and standard library; std::uniform_real_distribution does not promise that.
#pragma once

#include <cstdint>

namespace polydem {

class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

 private:
  std::uint64_t state_;
};

// A vector of three draws, made one per statement: the order in which a call's arguments are evaluated
// is unspecified, so T(draw(), draw(), draw()) gives another vector under clang than under GCC. z, y, x
// is GCC's order, in which the recorded fills, hashes and random test cases were made.
template <class T, class Draw>
T three_draws(Draw draw) {
  const double z = draw();
  const double y = draw();
  const double x = draw();
  return T(x, y, z);
}

}  // namespace polydem
