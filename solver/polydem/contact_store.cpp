#include "polydem/contact_store.hpp"

#include <type_traits>
#include <utility>

namespace polydem {

namespace {

template <class History>
History empty_history() {
  if constexpr (std::is_same_v<History, Vec3>) {
    return Vec3::Zero();  // Eigen leaves a default-constructed vector uninitialised
  } else {
    return History{};
  }
}

// New list from the candidates, carrying the history of pairs present in both (both sorted by (a, b)).
template <class History>
void carry_over(PairList<History>& list, CandidatePairs&& fresh) {
  PairList<History> next;
  next.a = std::move(fresh.a);
  next.b = std::move(fresh.b);
  next.history.assign(next.size(), empty_history<History>());
  for (std::size_t p = 0, q = 0; p < list.size() && q < next.size();) {
    const auto old_key = std::make_pair(list.a[p], list.b[p]);
    const auto new_key = std::make_pair(next.a[q], next.b[q]);
    if (old_key < new_key) {
      ++p;
    } else if (new_key < old_key) {
      ++q;
    } else {
      next.history[q++] = std::move(list.history[p++]);
    }
  }
  list = std::move(next);
}

// Drops the pairs that lost a body and renumbers the rest, keeping their order and history.
template <class History>
void remap_list(PairList<History>& list, const std::vector<std::uint8_t>& keep,
                const std::vector<std::uint32_t>& new_index) {
  std::size_t out = 0;
  for (std::size_t p = 0; p < list.size(); ++p) {
    if (!keep[list.a[p]] || !keep[list.b[p]]) continue;
    list.a[out] = new_index[list.a[p]];
    list.b[out] = new_index[list.b[p]];
    if (out != p) list.history[out] = std::move(list.history[p]);  // no self-move: it may empty a vector
    ++out;
  }
  list.a.resize(out), list.b.resize(out), list.history.resize(out);
}

}  // namespace

void ContactStore::merge(PairCandidates&& candidates) {
  for_each_pair_list([&](PairKind k, auto& list) { carry_over(list, std::move(candidates[index_of(k)])); });
}

void ContactStore::remap(const std::vector<std::uint8_t>& keep, const std::vector<std::uint32_t>& new_index) {
  for_each_pair_list([&](PairKind, auto& list) { remap_list(list, keep, new_index); });
  std::size_t out = 0;
  for (std::size_t i = 0; i < wall.size(); ++i) {
    if (!keep[i]) continue;
    if (out != i) wall[out] = std::move(wall[i]);
    ++out;
  }
  wall.resize(out);
}

SlotLayout ContactStore::slot_layout() const {
  SlotLayout layout;
  for_each_pair_list([&](PairKind k, const auto& list) {
    layout.first[index_of(k) + 1] = layout.first[index_of(k)] + list.size();
  });
  layout.bodies = wall.size();
  return layout;
}

std::uint32_t ContactStore::first_body(PairKind k, std::size_t p) const {
  std::uint32_t body = 0;
  for_each_pair_list([&](PairKind kind, const auto& list) {
    if (kind == k) body = list.a[p];
  });
  return body;
}

}  // namespace polydem
