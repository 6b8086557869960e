#include "codec/label_coder.h"

#include <algorithm>
#include <array>
#include <bit>
#include <string>

#include "format/range_coder.h"

namespace mc {
namespace {

// Per vertex, the label of the last triangle so far that has it as a corner (kNoLabel before
// the first).
constexpr uint32_t kNoLabel = UINT32_MAX;
class LastLabels {
 public:
  explicit LastLabels(std::span<const Triangle> triangles) {
    uint32_t top = 0;
    for (const Triangle& t : triangles) top = std::max({top, t[0], t[1], t[2]});
    last_.assign(triangles.empty() ? 0 : size_t(top) + 1, kNoLabel);
  }
  uint32_t at(uint32_t vertex) const { return last_[vertex]; }
  void set(const Triangle& t, uint32_t label) {
    for (uint32_t v : t) last_[v] = label;
  }

 private:
  std::vector<uint32_t> last_;
};

// The labels of the last earlier triangles at f's three corners, distinct, the most frequent
// first (ties in corner order).
struct Candidates {
  std::array<uint32_t, 3> label{};
  std::array<uint8_t, 3> count{};
  uint8_t size = 0;        // distinct labels
  uint8_t neighbours = 0;  // corners with an earlier triangle (1-3 when size > 0)

  bool contains(uint32_t l) const {
    for (uint8_t j = 0; j < size; ++j)
      if (label[j] == l) return true;
    return false;
  }
};

Candidates candidates_of(const Triangle& t, const LastLabels& last) {
  Candidates c;
  const uint32_t l0 = last.at(t[0]), l1 = last.at(t[1]), l2 = last.at(t[2]);
  if (l0 == l1 && l1 == l2) {  // inside a patch, nearly always
    if (l0 != kNoLabel) c = {{l0, 0, 0}, {3, 0, 0}, 1, 3};
    return c;
  }
  for (uint32_t l : {l0, l1, l2}) {
    if (l == kNoLabel) continue;
    ++c.neighbours;
    uint8_t j = 0;
    while (j < c.size && c.label[j] != l) ++j;
    if (j == c.size) c.label[c.size++] = l;
    ++c.count[j];
  }
  // Stable by count, descending (three entries at most).
  for (uint8_t i = 1; i < c.size; ++i)
    for (uint8_t j = i; j > 0 && c.count[j] > c.count[j - 1]; --j) {
      std::swap(c.count[j], c.count[j - 1]);
      std::swap(c.label[j], c.label[j - 1]);
    }
  return c;
}

// The labels used most recently, most recent first.
class RecentLabels {
 public:
  explicit RecentLabels(uint32_t patches) {
    for (uint32_t l = 0; l <= patches && size_ < kRecentLabels; ++l) list_[size_++] = l;
  }
  // The entries that are not candidates, in order.
  uint32_t eligible(const Candidates& c, std::array<uint32_t, kRecentLabels>& out) const {
    uint32_t n = 0;
    for (uint32_t i = 0; i < size_; ++i)
      if (!c.contains(list_[i])) out[n++] = list_[i];
    return n;
  }
  bool contains(uint32_t l) const {
    return std::find(list_.begin(), list_.begin() + size_, l) != list_.begin() + size_;
  }
  void use(uint32_t l) {
    if (size_ > 0 && list_[0] == l) return;
    uint32_t i = 0;
    while (i < size_ && list_[i] != l) ++i;
    if (i == size_) {
      if (size_ < kRecentLabels) ++size_;
      i = size_ - 1;
    }
    for (; i > 0; --i) list_[i] = list_[i - 1];
    list_[0] = l;
  }

 private:
  std::array<uint32_t, kRecentLabels> list_{};
  uint32_t size_ = 0;
};

// The adaptive probabilities: same[j][n - 1][s - 1][z] for "the label is candidate j" with n
// corners with an earlier triangle, s distinct candidates and z = candidate j is label 0
// (never used for a unanimous triangle); rank[b] for "the rank is above b"; gap[k] for the
// k-th prefix bit of a gap.
struct LabelModels {
  fmt::BitModel same[3][3][3][2];
  fmt::BitModel rank[kRecentLabels];
  fmt::BitModel gap[kMaxGapPrefix + 1];

  fmt::BitModel& same_as(const Candidates& c, uint8_t j) {
    return same[j][c.neighbours - 1][c.size - 1][c.label[j] == 0 ? 1 : 0];
  }
};

int label_bits(uint32_t patches) { return int(std::bit_width(patches)); }

// Unanimous: at least two corners have an earlier triangle, and all of those carry one label
// (inside a patch; a corner that no triangle had yet is the traversal's new vertex).
bool unanimous(const Candidates& c) { return c.neighbours >= 2 && c.size == 1; }
// The same test on the corners' last labels.
bool agree(uint32_t l0, uint32_t l1, uint32_t l2) {
  if (l0 == kNoLabel) return l1 != kNoLabel && l1 == l2;
  return (l1 == l0 || l1 == kNoLabel) && (l2 == l0 || l2 == kNoLabel) &&
         (l1 != kNoLabel || l2 != kNoLabel);
}

// A gap g >= 0 as order-0 Exp-Golomb: n = bit_width(g + 1) - 1 prefix ones (adaptive, one
// model per position), a zero, then the low n bits of g + 1 in bypass bits.
void encode_gap(fmt::RangeEncoder& coder, LabelModels& models, uint64_t g) {
  const uint64_t v = g + 1;
  const int n = int(std::bit_width(v)) - 1;
  for (int k = 0; k < n; ++k) coder.encode_bit(models.gap[k], 1);
  coder.encode_bit(models.gap[n], 0);
  coder.encode_bypass(uint32_t(v & ((uint64_t(1) << n) - 1)), n);
}

StatusOr<uint64_t> decode_gap(fmt::RangeDecoder& coder, LabelModels& models) {
  int n = 0;
  while (coder.decode_bit(models.gap[n]) != 0)
    if (++n > kMaxGapPrefix) return corrupt_stream("predicted frame: label gap too long");
  return ((uint64_t(1) << n) | coder.decode_bypass(n)) - 1;
}

}  // namespace

std::vector<uint8_t> encode_context_labels(std::span<const Triangle> triangles,
                                           std::span<const uint32_t> labels, uint32_t patches) {
  if (triangles.empty()) return {};
  // First the unanimous triangles (the decoder sees the same), and for each the unanimous
  // triangles from it up to the next exception (a label other than its corners').
  std::vector<uint64_t> run;
  {
    LastLabels last(triangles);
    std::vector<uint8_t> exception;
    for (size_t f = 0; f < triangles.size(); ++f) {
      const Candidates c = candidates_of(triangles[f], last);
      if (unanimous(c)) exception.push_back(c.label[0] != labels[f]);
      last.set(triangles[f], labels[f]);
    }
    run.resize(exception.size());
    uint64_t ahead = 0;
    for (size_t u = exception.size(); u-- > 0;) {
      ahead = exception[u] ? 0 : ahead + 1;
      run[u] = ahead;
    }
  }
  LastLabels last(triangles);
  LabelModels models;
  RecentLabels recent(patches);
  fmt::RangeEncoder coder;
  std::array<uint32_t, kRecentLabels> eligible{};
  int64_t gap_left = -1;  // unanimous triangles left before the next exception (-1: not coded)
  size_t u = 0;           // unanimous triangles so far
  for (size_t f = 0; f < triangles.size(); ++f) {
    const uint32_t label = labels[f];
    const Candidates c = candidates_of(triangles[f], last);
    bool coded = false;
    if (unanimous(c)) {
      if (gap_left < 0) {
        encode_gap(coder, models, run[u]);
        gap_left = int64_t(run[u]);
      }
      ++u;
      if (gap_left > 0) {
        --gap_left;
        coded = true;  // the corners' label, no bits
      } else {
        gap_left = -1;  // an exception: coded below, the next unanimous triangle codes a gap
      }
    } else {
      for (uint8_t j = 0; j < c.size && !coded; ++j) {
        coded = c.label[j] == label;
        coder.encode_bit(models.same_as(c, j), coded ? 1 : 0);
      }
    }
    if (!coded) {
      const uint32_t n = recent.eligible(c, eligible);
      uint32_t r = 0;
      while (r < n && eligible[r] != label) ++r;
      for (uint32_t b = 0; b < n; ++b) {
        coder.encode_bit(models.rank[b], r > b ? 1 : 0);
        if (r == b) break;
      }
      if (r == n) coder.encode_bypass(label, label_bits(patches));
    }
    recent.use(label);
    last.set(triangles[f], label);
  }
  return coder.finish();
}

StatusOr<std::vector<uint32_t>> decode_context_labels(std::span<const Triangle> triangles,
                                                      uint32_t patches,
                                                      std::span<const uint8_t> bytes) {
  std::vector<uint32_t> labels(triangles.size(), 0);
  if (triangles.empty()) {
    if (!bytes.empty()) return corrupt_stream("predicted frame: labels for no triangles");
    return labels;
  }
  LastLabels last(triangles);
  LabelModels models;
  RecentLabels recent(patches);
  fmt::RangeDecoder coder(bytes);
  std::array<uint32_t, kRecentLabels> eligible{};
  const int width = label_bits(patches);
  uint64_t gap_left = 0;
  bool gap_coded = false;
  for (size_t f = 0; f < triangles.size(); ++f) {
    const Triangle& t = triangles[f];
    if (const uint32_t l0 = last.at(t[0]), l1 = last.at(t[1]), l2 = last.at(t[2]);
        gap_left > 0 && agree(l0, l1, l2)) {
      const uint32_t l = l0 != kNoLabel ? l0 : l1;
      // The common case inside a patch, without building the candidates: the corners' label,
      // most likely already the most recent.
      --gap_left;
      labels[f] = l;
      recent.use(l);
      last.set(t, l);
      continue;
    }
    const Candidates c = candidates_of(t, last);
    bool decoded = false;
    if (unanimous(c)) {
      if (!gap_coded) {
        MC_ASSIGN_OR_RETURN(gap_left, decode_gap(coder, models));
        gap_coded = true;
      }
      if (gap_left > 0) {
        --gap_left;
        labels[f] = c.label[0];
        decoded = true;
      } else {
        gap_coded = false;
      }
    } else {
      for (uint8_t j = 0; j < c.size && !decoded; ++j)
        if (coder.decode_bit(models.same_as(c, j)) != 0) {
          labels[f] = c.label[j];
          decoded = true;
        }
    }
    if (!decoded) {
      const uint32_t n = recent.eligible(c, eligible);
      uint32_t r = 0;
      while (r < n && coder.decode_bit(models.rank[r]) != 0) ++r;
      if (r < n) {
        labels[f] = eligible[r];
      } else {
        const uint32_t l = coder.decode_bypass(width);
        // The encoder names a label here only when it is neither a candidate nor recent.
        if (l > patches || c.contains(l) || recent.contains(l))
          return corrupt_stream("predicted frame: label " + std::to_string(l) +
                                " coded explicitly (" + std::to_string(patches) + " patches)");
        labels[f] = l;
      }
    }
    recent.use(labels[f]);
    last.set(triangles[f], labels[f]);
  }
  MC_RETURN_IF_ERROR(coder.finish());
  return labels;
}

}  // namespace mc
