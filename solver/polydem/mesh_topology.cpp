#include "polydem/mesh_topology.hpp"

#include <algorithm>
#include <map>
#include <numeric>

namespace polydem {

DisjointSets::DisjointSets(int n) : parent_(static_cast<std::size_t>(n)) {
  std::iota(parent_.begin(), parent_.end(), 0);
}

int DisjointSets::find(int i) {
  while (parent_[i] != i) i = parent_[i] = parent_[parent_[i]];
  return i;
}

void DisjointSets::unite(int a, int b) {
  const int ra = find(a), rb = find(b);
  parent_[std::max(ra, rb)] = std::min(ra, rb);
}

std::vector<int> DisjointSets::labels() {
  const int n = static_cast<int>(parent_.size());
  std::vector<int> label_of_root(parent_.size(), -1), labels(parent_.size());
  int next = 0;
  for (int i = 0; i < n; ++i) {
    int& l = label_of_root[find(i)];
    if (l < 0) l = next++;
    labels[i] = l;
  }
  return labels;
}

WeldedVertices weld_vertices(const std::vector<Vec3>& vertices, double tolerance) {
  const int n = static_cast<int>(vertices.size());
  std::vector<int> order(vertices.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return vertices[a].x() < vertices[b].x(); });
  DisjointSets sets(n);
  for (std::size_t k = 0; k < order.size(); ++k) {
    const int i = order[k];
    for (std::size_t m = k + 1; m < order.size(); ++m) {
      const int j = order[m];
      if (vertices[j].x() - vertices[i].x() > tolerance) break;
      if ((vertices[j] - vertices[i]).norm() <= tolerance) sets.unite(i, j);
    }
  }
  // The root of each set is its lowest index (unite keeps the smaller root), met first in input order.
  WeldedVertices out;
  out.remap.assign(vertices.size(), -1);
  for (int i = 0; i < n; ++i) {
    const int r = sets.find(i);
    if (out.remap[r] < 0) {
      out.remap[r] = static_cast<int>(out.vertices.size());
      out.vertices.push_back(vertices[r]);
    }
    out.remap[i] = out.remap[r];
  }
  return out;
}

TriangleEdges triangle_edges(const std::vector<std::array<int, 3>>& triangles) {
  TriangleEdges e;
  std::map<std::pair<int, int>, int> ids;
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    std::array<int, 3> of{};
    for (int k = 0; k < 3; ++k) {
      const int a = triangles[t][k], b = triangles[t][(k + 1) % 3];
      const auto [it, inserted] = ids.try_emplace({std::min(a, b), std::max(a, b)}, e.count());
      if (inserted) {
        e.vertices.push_back({std::min(a, b), std::max(a, b)});
        e.uses.emplace_back();
      }
      e.uses[it->second].push_back(EdgeUse{static_cast<int>(t), a < b});
      of[k] = it->second;
    }
    e.of_triangle.push_back(of);
  }
  return e;
}

std::vector<int> TriangleEdges::by_vertices() const {
  std::vector<int> order(vertices.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return vertices[a] < vertices[b]; });
  return order;
}

}  // namespace polydem
