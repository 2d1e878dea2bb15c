#include "polydem/sleep.hpp"

namespace polydem {

SleepUpdate SleepTracker::update(World& w, const SleepSettings& settings, const NeighbourLists& lists,
                                 double dt) {
  const std::size_t n = w.body_count();
  const double limit_sq = settings.speed * settings.speed;
  fast_.assign(n, 0);
  disturbed_.assign(n, 0);
  woken_.assign(n, 0);
  // Fast: awake and moving at the threshold or faster, by the centre's speed or the rim's (|w| R).
  for (std::size_t i = 0; i < n; ++i) {
    if (w.asleep[i]) continue;
    const double rim_sq = w.angular_velocity[i].squaredNorm() * w.radius[i] * w.radius[i];
    fast_[i] = w.velocity[i].squaredNorm() >= limit_sq || rim_sq >= limit_sq ? 1 : 0;
  }
  // Disturbed: fast, next to a fast body (a candidate pair, within the skin), or in reach of a moving wall.
  for (std::size_t i = 0; i < n; ++i) disturbed_[i] = fast_[i];
  w.contacts.for_each_pair_list([&](PairKind, const auto& list) {
    for (std::size_t p = 0; p < list.size(); ++p) {
      const std::uint32_t a = list.a[p], b = list.b[p];
      disturbed_[a] |= fast_[b], disturbed_[b] |= fast_[a];
    }
  });
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t k = lists.wall_offset[i]; k < lists.wall_offset[i + 1]; ++k) {
      if (!w.wall_velocity[lists.wall_refs[k].wall].isZero(0.0)) {
        disturbed_[i] = 1;
        break;
      }
    }
  }
  SleepUpdate u;
  for (std::size_t i = 0; i < n; ++i) {
    if (w.asleep[i] && disturbed_[i]) woken_[i] = 1;
  }
  // The ring: sleeping bodies touching a body woken above wake too.
  w.contacts.for_each_pair_list([&](PairKind, const auto& list) {
    for (std::size_t p = 0; p < list.size(); ++p) {
      const std::uint32_t a = list.a[p], b = list.b[p];
      if (!(woken_[a] == 1 && w.asleep[b]) && !(woken_[b] == 1 && w.asleep[a])) continue;
      const double reach = w.radius[a] + w.radius[b];
      if ((w.position[b] - w.position[a]).squaredNorm() >= reach * reach) continue;
      if (woken_[a] == 1 && w.asleep[b] && !woken_[b]) woken_[b] = 2;
      if (woken_[b] == 1 && w.asleep[a] && !woken_[a]) woken_[a] = 2;
    }
  });
  for (std::size_t i = 0; i < n; ++i) {
    if (woken_[i]) {
      w.asleep[i] = 0;
      w.slow_time[i] = 0.0;
      ++u.woken;
      continue;
    }
    if (w.asleep[i]) {
      ++u.asleep;
      continue;
    }
    w.slow_time[i] = disturbed_[i] ? 0.0 : w.slow_time[i] + dt;
    if (w.slow_time[i] < settings.time) continue;
    w.asleep[i] = 1;
    w.velocity[i].setZero();
    w.angular_velocity[i].setZero();
    w.angular_momentum[i].setZero();
    ++u.fell;
    ++u.asleep;
  }
  return u;
}

}  // namespace polydem
