#include "codec/seam_strip.h"

#include <algorithm>
#include <array>
#include <bit>
#include <optional>
#include <string>
#include <unordered_map>

#include "format/range_coder.h"

namespace mc {
namespace {

constexpr int kCandidates = 4;  // candidates tried before an explicit index

uint64_t key(uint32_t a, uint32_t b) { return uint64_t(a) << 32 | b; }

// The adaptive probabilities of one strip; both sides start from the same state.
struct StripModels {
  fmt::BitModel attach[3];  // by the previous triangle's open edges: 1, 2, 3
  fmt::BitModel choose2, choose3[2];
  // The third corner of an attached triangle, by the candidate the one before took (the first,
  // the second, or neither); the second and third corners of a fresh triangle.
  fmt::BitModel third[3][kCandidates];
  fmt::BitModel fresh_second[kCandidates], fresh_third[kCandidates];
};

// Up to kCandidates distinct vertices, ascending: the least of those offered.
struct Least {
  std::array<uint32_t, kCandidates> v{};
  int n = 0;
  void offer(uint32_t x) {
    for (int i = 0; i < n; ++i)
      if (v[size_t(i)] == x) return;
    if (n == kCandidates && x > v[size_t(n - 1)]) return;
    int i = n < kCandidates ? n++ : n - 1;
    for (; i > 0 && v[size_t(i - 1)] > x; --i) v[size_t(i)] = v[size_t(i - 1)];
    v[size_t(i)] = x;
  }
};

// Directed edges with flags (open addressing, linear probing, at most half full).
class EdgeTable {
 public:
  static constexpr uint8_t kStatic = 1, kAdded = 2;
  uint8_t flags(uint64_t k) const {
    if (keys_.empty()) return 0;
    for (size_t i = slot(k);; i = (i + 1) & (keys_.size() - 1)) {
      if (keys_[i] == k) return flags_[i];
      if (keys_[i] == kEmpty) return 0;
    }
  }
  // Sets `flag` on k; true if k did not have it.
  bool set(uint64_t k, uint8_t flag) {
    if (2 * (size_ + 1) > keys_.size()) rehash(keys_.empty() ? 64 : 2 * keys_.size());
    for (size_t i = slot(k);; i = (i + 1) & (keys_.size() - 1)) {
      if (keys_[i] == kEmpty) {
        keys_[i] = k;
        flags_[i] = flag;
        ++size_;
        return true;
      }
      if (keys_[i] == k) {
        const bool had = (flags_[i] & flag) != 0;
        flags_[i] = uint8_t(flags_[i] | flag);
        return !had;
      }
    }
  }
  // Room for `n` edges without growing.
  void reserve(size_t n) {
    size_t size = 64;
    while (size < 2 * (n + 1)) size *= 2;
    if (size > keys_.size()) rehash(size);
  }

 private:
  static constexpr uint64_t kEmpty = UINT64_MAX;  // no edge has two corners at 2^32 - 1
  size_t slot(uint64_t k) const {
    return size_t((k * 0x9E3779B97F4A7C15ull) >> (64 - std::countr_zero(keys_.size())));
  }
  void rehash(size_t size) {
    std::vector<uint64_t> old_keys = std::move(keys_);
    std::vector<uint8_t> old_flags = std::move(flags_);
    keys_.assign(size, kEmpty);
    flags_.assign(size, 0);
    size_ = 0;
    for (size_t i = 0; i < old_keys.size(); ++i)
      if (old_keys[i] != kEmpty) set(old_keys[i], old_flags[i]);
  }
  std::vector<uint64_t> keys_;
  std::vector<uint8_t> flags_;
  size_t size_ = 0;
};

// The directed edges the decoder has (spec/FORMAT.md "Strip coding"): the static ones (the
// reused boundary and every edge of the remainder's triangles) and those of the strip
// triangles decoded so far, in one table, and at each vertex a list of its out- and in-edges
// that can be open (the static ones whose reverse is not static, and the added ones).
class StripEdges {
 public:
  // The region's edges are between vertices below its vertex_count (both callers' output
  // corners are). The table is made large enough for the strip's edges too, so that it rarely
  // grows (measured: fastest on tvmc-collision's strips).
  explicit StripEdges(const StripRegion& region) : n_(region.vertex_count) {
    std::vector<uint64_t> distinct;
    distinct.reserve(region.reused_boundary.size() + 3 * region.remainder.size());
    edges_.reserve(2 * distinct.capacity());
    nodes_.reserve(2 * distinct.capacity());
    auto add_static = [&](uint32_t a, uint32_t b) {
      if (a < n_ && b < n_ && edges_.set(key(a, b), EdgeTable::kStatic))
        distinct.push_back(key(a, b));
    };
    for (uint64_t e : region.reused_boundary) add_static(uint32_t(e >> 32), uint32_t(e));
    for (const Triangle& t : region.remainder)
      for (int k = 0; k < 3; ++k) add_static(t[size_t(k)], t[size_t((k + 1) % 3)]);
    budget_ = kStripWorkBase + kStripWorkFactor * uint64_t(distinct.size());
    out_.assign(n_, kNil);
    in_.assign(n_, kNil);
    // Only a static edge whose reverse is not static can ever be open.
    for (uint64_t e : distinct)
      if (edges_.flags(e << 32 | e >> 32) == 0) link(uint32_t(e >> 32), uint32_t(e));
  }

  // Each triangle added raises the work bound by kStripWorkFactor x its three edges.
  void add(const Triangle& t) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = t[size_t(k)], b = t[size_t((k + 1) % 3)];
      if (edges_.set(key(a, b), EdgeTable::kAdded)) link(a, b);
    }
    budget_ += 3 * kStripWorkFactor;
  }

  bool present(uint32_t a, uint32_t b) const { return edges_.flags(key(a, b)) != 0; }
  // An edge whose reverse nobody has: a triangle may still take its other side.
  bool open(uint32_t a, uint32_t b) const { return present(a, b) && !present(b, a); }

  // The third corners x that triangle (a, b, x) can take along an open edge: the kCandidates
  // least ends of open edges a -> x, then the kCandidates least starts of open edges x -> b,
  // without a, b and repeats; the first kCandidates of those. False past the work bound.
  bool candidates(uint32_t a, uint32_t b, std::vector<uint32_t>& out) {
    Least ends, starts;
    // Every scanned edge is present: it is open when its reverse is not.
    if (!least(a, out_, ends, [&](uint32_t x) { return x != b && !present(x, a); })) return false;
    if (!least(b, in_, starts, [&](uint32_t x) { return x != a && !present(b, x); })) return false;
    join(ends, starts, out);
    return true;
  }

  // The second corners b that a fresh triangle (a, b, x) can take along an open edge: the
  // kCandidates least starts of open edges b -> a, then the kCandidates least ends of open
  // edges a -> b, without a and repeats; the first kCandidates of those.
  bool second_candidates(uint32_t a, std::vector<uint32_t>& out) {
    Least starts, ends;
    if (!least(a, in_, starts, [&](uint32_t x) { return !present(a, x); })) return false;
    if (!least(a, out_, ends, [&](uint32_t x) { return !present(x, a); })) return false;
    join(starts, ends, out);
    return true;
  }

 private:
  static constexpr uint32_t kNil = UINT32_MAX;
  struct Node {
    uint32_t x, next;
  };

  static void join(const Least& first, const Least& second, std::vector<uint32_t>& out) {
    out.clear();
    for (const Least* list : {&first, &second})
      for (int i = 0; i < list->n; ++i)
        if (out.size() < size_t(kCandidates) &&
            std::find(out.begin(), out.end(), list->v[size_t(i)]) == out.end())
          out.push_back(list->v[size_t(i)]);
  }

  // Files a -> b in a's list of out-edges and b's list of in-edges.
  void link(uint32_t a, uint32_t b) {
    nodes_.push_back({b, out_[a]});
    out_[a] = uint32_t(nodes_.size() - 1);
    nodes_.push_back({a, in_[b]});
    in_[b] = uint32_t(nodes_.size() - 1);
  }

  // The kCandidates least distinct neighbours x of v that `keep` accepts, over the edges in v's
  // list (`heads`: out_ or in_): every static edge at v whose reverse is not static (no other can
  // ever be open) and every added edge at v, one unit of work each.
  template <class Keep>
  bool least(uint32_t v, const std::vector<uint32_t>& heads, Least& out, Keep keep) {
    for (uint32_t k = heads[v]; k != kNil; k = nodes_[k].next) {
      if (!spend()) return false;
      if (keep(nodes_[k].x)) out.offer(nodes_[k].x);
    }
    return true;
  }
  bool spend() { return work_++ < budget_; }

  uint32_t n_;
  EdgeTable edges_;
  std::vector<uint32_t> out_, in_;  // each vertex's first node of out- and in-edges, or kNil
  std::vector<Node> nodes_;
  uint64_t work_ = 0, budget_ = 0;
};

int index_width(uint32_t vertex_count) {
  return std::max(1, int(std::bit_width(vertex_count - 1)));
}

Status work_exceeded() {
  return limit_exceeded("predicted frame strip: open edges scanned past the work bound");
}

// Both sides run the same steps; the encoder's Io codes the values it is given, the decoder's
// returns the values it reads (and ignores the ones given).
struct EncodeIo {
  fmt::RangeEncoder coder;
  int bit(fmt::BitModel& m, int b) {
    coder.encode_bit(m, b);
    return b;
  }
  uint32_t bypass(uint32_t v, int width) {
    coder.encode_bypass(v, width);
    return v;
  }
};
struct DecodeIo {
  fmt::RangeDecoder coder;
  int bit(fmt::BitModel& m, int) { return coder.decode_bit(m); }
  uint32_t bypass(uint32_t, int width) { return coder.decode_bypass(width); }
};

// The edges of a triangle that are open, by the corner each starts at, ascending.
struct OpenEdges {
  std::array<int, 3> k{};
  int n = 0;
  bool empty() const { return n == 0; }
  size_t size() const { return size_t(n); }
  int operator[](size_t i) const { return k[i]; }
};

// What the encoder wants coded next: the open edge of the previous triangle it attaches to
// (an index into its open edges, or -1 for a fresh triangle) and the triangle, rotated as it
// is coded.
struct Want {
  int attach = -1;
  Triangle t{};
};

template <class Io>
class StripCoder {
 public:
  StripCoder(const StripRegion& region, Io io)
      : edges_(region),
        io_(std::move(io)),
        n_(region.vertex_count),
        width_(index_width(region.vertex_count)) {}

  // The open edges of the last triangle coded (none before the first).
  OpenEdges open() const {
    OpenEdges out;
    if (!previous_) return out;
    for (int k = 0; k < 3; ++k)
      if (edges_.open((*previous_)[size_t(k)], (*previous_)[size_t((k + 1) % 3)]))
        out.k[size_t(out.n++)] = k;
    return out;
  }

  // Codes one triangle (`want` from the encoder; the decoder's is ignored) and returns it.
  StatusOr<Triangle> code(const OpenEdges& open, const Want& want) {
    const bool attached =
        !open.empty() && io_.bit(models_.attach[open.size() - 1], want.attach >= 0);
    Triangle t;
    if (attached) {
      int chosen = 0;
      if (open.size() == 2) chosen = io_.bit(models_.choose2, want.attach);
      if (open.size() == 3 && io_.bit(models_.choose3[0], want.attach != 0))
        chosen = 1 + io_.bit(models_.choose3[1], want.attach != 1);
      const Triangle& p = *previous_;
      t[0] = p[size_t((open[size_t(chosen)] + 1) % 3)];
      t[1] = p[size_t(open[size_t(chosen)])];
      if (!edges_.candidates(t[0], t[1], list_)) return work_exceeded();
      int hit = 0;
      MC_ASSIGN_OR_RETURN(t[2], vertex(models_.third[previous_hit_], want.t[2], &hit));
      previous_hit_ = std::min(hit, 2);
    } else {
      MC_ASSIGN_OR_RETURN(t[0], explicit_vertex(want.t[0]));
      if (!edges_.second_candidates(t[0], list_)) return work_exceeded();
      MC_ASSIGN_OR_RETURN(t[1], vertex(models_.fresh_second, want.t[1], nullptr));
      if (!edges_.candidates(t[0], t[1], list_)) return work_exceeded();
      MC_ASSIGN_OR_RETURN(t[2], vertex(models_.fresh_third, want.t[2], nullptr));
      previous_hit_ = 2;
    }
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
      return corrupt_stream("predicted frame strip: a triangle repeats a corner");
    edges_.add(t);
    previous_ = t;
    return t;
  }

  StripEdges& edges() { return edges_; }
  Io& io() { return io_; }

 private:
  // One of the candidates in list_ (an adaptive decision each), else an explicit index.
  StatusOr<uint32_t> vertex(fmt::BitModel (&models)[kCandidates], uint32_t want, int* hit) {
    const size_t tried = std::min<size_t>(list_.size(), kCandidates);
    const size_t at = size_t(std::find(list_.begin(), list_.end(), want) - list_.begin());
    for (size_t c = 0; c < tried; ++c)
      if (io_.bit(models[c], at == c)) {
        if (hit) *hit = int(c);
        return list_[c];
      }
    if (hit) *hit = kCandidates;
    return explicit_vertex(want);
  }
  StatusOr<uint32_t> explicit_vertex(uint32_t want) {
    const uint32_t v = io_.bypass(want, width_);
    if (v >= n_)
      return corrupt_stream("predicted frame strip: vertex " + std::to_string(v) + " of " +
                            std::to_string(n_));
    return v;
  }

  StripEdges edges_;
  Io io_;
  StripModels models_;
  uint32_t n_;
  int width_;
  std::optional<Triangle> previous_;
  int previous_hit_ = 2;
  std::vector<uint32_t> list_;
};

// The rotation of a fresh triangle that codes cheapest: its second corner, then its third,
// among their candidates (the first rotation on a tie).
Triangle fresh_rotation(StripEdges& edges, const Triangle& t) {
  Triangle best = t;
  size_t best_cost = SIZE_MAX;
  std::vector<uint32_t> list;
  Triangle r = t;
  for (int k = 0; k < 3; ++k, r = {r[1], r[2], r[0]}) {
    size_t cost = 0;
    if (!edges.second_candidates(r[0], list)) return t;
    cost += size_t(std::find(list.begin(), list.end(), r[1]) - list.begin()) * 8;
    if (!edges.candidates(r[0], r[1], list)) return t;
    cost += size_t(std::find(list.begin(), list.end(), r[2]) - list.begin());
    if (cost < best_cost) {
      best_cost = cost;
      best = r;
    }
  }
  return best;
}

}  // namespace

StatusOr<CodedStrip> encode_strip(const StripRegion& region, std::span<const Triangle> strip) {
  CodedStrip out;
  if (strip.empty()) return out;
  const uint32_t n = region.vertex_count;
  for (const Triangle& t : strip)
    if (t[0] >= n || t[1] >= n || t[2] >= n || t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
      return invalid_argument("strip triangle with a corner out of range or repeated");
  // Which strip triangles hold each directed edge, and how many strip neighbours each has:
  // chains are started at their ends (fewest neighbours first), then in input order.
  std::unordered_map<uint64_t, std::vector<uint32_t>> holder;
  for (uint32_t i = 0; i < strip.size(); ++i)
    for (int k = 0; k < 3; ++k)
      holder[key(strip[i][size_t(k)], strip[i][size_t((k + 1) % 3)])].push_back(i);
  std::vector<uint32_t> neighbours(strip.size(), 0), starts(strip.size());
  for (uint32_t i = 0; i < strip.size(); ++i) {
    starts[i] = i;
    for (int k = 0; k < 3; ++k)
      if (auto it = holder.find(key(strip[i][size_t((k + 1) % 3)], strip[i][size_t(k)]));
          it != holder.end())
        neighbours[i] += uint32_t(it->second.size());
  }
  std::stable_sort(starts.begin(), starts.end(),
                   [&](uint32_t a, uint32_t b) { return neighbours[a] < neighbours[b]; });

  StripCoder<EncodeIo> coder(region, EncodeIo{});
  std::vector<bool> done(strip.size(), false);
  size_t next_start = 0;
  for (size_t coded = 0; coded < strip.size(); ++coded) {
    const OpenEdges open = coder.open();
    // Attach to the previous triangle's first open edge that an uncoded triangle takes.
    Want want;
    uint32_t next = 0;
    for (size_t c = 0; c < open.size() && want.attach < 0; ++c) {
      const Triangle& p = out.triangles.back();
      const uint32_t u = p[size_t(open[c])], v = p[size_t((open[c] + 1) % 3)];
      if (auto it = holder.find(key(v, u)); it != holder.end())
        for (uint32_t i : it->second)
          if (!done[i]) {
            want.attach = int(c);
            next = i;
            want.t = strip[i];
            while (!(want.t[0] == v && want.t[1] == u)) want.t = {want.t[1], want.t[2], want.t[0]};
            break;
          }
    }
    if (want.attach < 0) {
      while (done[starts[next_start]]) ++next_start;
      next = starts[next_start];
      want.t = fresh_rotation(coder.edges(), strip[next]);
    }
    MC_ASSIGN_OR_RETURN(const Triangle t, coder.code(open, want));
    out.triangles.push_back(t);
    done[next] = true;
  }
  out.bytes = coder.io().coder.finish();
  return out;
}

StatusOr<std::vector<Triangle>> decode_strip(const StripRegion& region, uint32_t count,
                                             std::span<const uint8_t> bytes) {
  std::vector<Triangle> out;
  if (count == 0) {
    if (!bytes.empty()) return corrupt_stream("predicted frame strip: bytes without triangles");
    return out;
  }
  if (region.vertex_count < 3)
    return corrupt_stream("predicted frame strip: fewer than three vertices");
  out.reserve(count);
  StripCoder<DecodeIo> coder(region, DecodeIo{fmt::RangeDecoder(bytes)});
  for (uint32_t i = 0; i < count; ++i) {
    MC_ASSIGN_OR_RETURN(const Triangle t, coder.code(coder.open(), Want{}));
    out.push_back(t);
  }
  MC_RETURN_IF_ERROR(coder.io().coder.finish().with_context("predicted frame strip"));
  return out;
}

}  // namespace mc
