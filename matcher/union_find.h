// Disjoint sets over 0..n-1 with path halving. The smaller index becomes the root of a union,
// so roots (and component numbers built from them) depend on the sets, not on the order of
// the unions. Internal to matcher/: components in preprocess, fans and boundary loops in
// manifold.
#pragma once

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <vector>

namespace mc::match {

class UnionFind {
 public:
  explicit UnionFind(size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0u); }
  uint32_t find(uint32_t x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  void unite(uint32_t a, uint32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
  }
  // Back to n singletons, reusing the storage.
  void reset(size_t n) {
    parent_.resize(n);
    std::iota(parent_.begin(), parent_.end(), 0u);
  }

 private:
  std::vector<uint32_t> parent_;
};

}  // namespace mc::match
