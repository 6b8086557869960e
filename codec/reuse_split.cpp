// Splits of reused triangles (format 1.8): see reuse_split.h and spec/FORMAT.md "Reuse splits".
// All arithmetic on positions is binary64 in the order written (the codec is compiled with
// -ffp-contract=off), so the encoder's split region and the decoder's are the same bits.
#include "codec/reuse_split.h"

#include <cmath>
#include <string>

#include "format/range_coder.h"

namespace mc {
namespace {

using Vec3d = std::array<double, 3>;

Vec3d to_d(const Vec3f& p) { return {double(p[0]), double(p[1]), double(p[2])}; }

Vec3d sub(const Vec3d& a, const Vec3d& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }

Vec3d cross(const Vec3d& a, const Vec3d& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

// x / |x|, or zero when |x| is 0 (or not finite).
Vec3d normalized(const Vec3d& x) {
  const double n = std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
  if (!(n > 0.0) || !std::isfinite(n)) return {0.0, 0.0, 0.0};
  return {x[0] / n, x[1] / n, x[2] / n};
}

// The unit normal of triangle t (zero without area).
Vec3d unit_normal(const Mesh& mesh, const Triangle& t) {
  const Vec3d a = to_d(mesh.positions[t[0]]);
  return normalized(cross(sub(to_d(mesh.positions[t[1]]), a), sub(to_d(mesh.positions[t[2]]), a)));
}

// The adaptive probabilities of one Splits field (spec/FORMAT.md "Reuse splits"): a signed
// Elias-gamma code for the triangle differences and one for the offsets (the bit length in
// unary with a probability per position, the bits below the leading one in bypass, then the
// sign), and a two-bit tree for the kinds.
struct SignedModels {
  static constexpr int kLengths = 33;  // |value| < 2^32: at most 32 bits
  fmt::BitModel length[kLengths];
  fmt::BitModel sign;
};
struct SplitModels {
  SignedModels triangle, offset;
  fmt::BitModel kind_high, kind_low[2];
};

void put_signed(fmt::RangeEncoder& coder, SignedModels& m, int64_t value) {
  const uint64_t magnitude = uint64_t(value < 0 ? -value : value);
  int n = 0;
  while (n < 64 && (magnitude >> n) != 0) ++n;
  for (int i = 0; i < n; ++i) coder.encode_bit(m.length[i], 1);
  coder.encode_bit(m.length[n], 0);  // n <= 32
  if (n == 0) return;
  if (n > 1) coder.encode_bypass(uint32_t(magnitude & ((uint64_t(1) << (n - 1)) - 1)), n - 1);
  coder.encode_bit(m.sign, value < 0);
}

StatusOr<int64_t> get_signed(fmt::RangeDecoder& coder, SignedModels& m) {
  int n = 0;
  while (n < SignedModels::kLengths && coder.decode_bit(m.length[n]) == 1) ++n;
  if (n == SignedModels::kLengths) return corrupt_stream("reuse splits: a value of 33 bits");
  if (n == 0) return int64_t(0);
  const int64_t magnitude = int64_t((uint64_t(1) << (n - 1)) | coder.decode_bypass(n - 1));
  return coder.decode_bit(m.sign) ? -magnitude : magnitude;
}

}  // namespace

ReuseRefiner::ReuseRefiner(Mesh& mesh, std::span<const uint64_t> boundary)
    : mesh_(mesh), on_boundary_(mesh.vertex_count(), 0) {
  for (uint64_t e : boundary)
    for (uint64_t v : {e >> 32, e & 0xffffffffu})
      if (v < on_boundary_.size()) on_boundary_[size_t(v)] = 1;
}

void ReuseRefiner::index_triangles() {
  incidence_ = vertex_triangles(mesh_.triangles, mesh_.positions.size());
  budget_ = kSplitWorkBase + kSplitWorkFactor * uint64_t(mesh_.triangles.size());
  indexed_ = true;
}

void ReuseRefiner::add_incidence(uint32_t vertex, uint32_t triangle) {
  if (indexed_) added_[vertex].push_back(triangle);
}

StatusOr<std::pair<int, uint32_t>> ReuseRefiner::edge_owners(uint32_t from, uint32_t to) {
  int count = 0;
  uint32_t first = UINT32_MAX;
  auto visit = [&](uint32_t f) {
    const Triangle& t = mesh_.triangles[f];
    for (int k = 0; k < 3; ++k)
      if (t[size_t(k)] == from && t[size_t((k + 1) % 3)] == to) {
        if (count == 0)
          first = f, count = 1;
        else if (f != first)
          count = 2;
        return;
      }
  };
  const std::span<const uint32_t> at = incidence_.at(from);
  const auto more = added_.find(from);
  work_ += at.size() + (more == added_.end() ? 0 : more->second.size());
  if (work_ > budget_) return limit_exceeded("reuse splits: past the work bound");
  for (uint32_t f : at) visit(f);
  if (more != added_.end())
    for (uint32_t f : more->second) visit(f);
  return std::pair<int, uint32_t>(count, first);
}

StatusOr<SplitPlace> ReuseRefiner::place(uint32_t triangle, uint8_t edge) {
  if (triangle >= mesh_.triangles.size())
    return corrupt_stream("reuse split: triangle " + std::to_string(triangle) + " of " +
                          std::to_string(mesh_.triangles.size()));
  if (edge >= kSplitKinds)
    return corrupt_stream("reuse split: kind " + std::to_string(edge) + " (0..3)");
  const Triangle& t = mesh_.triangles[triangle];
  SplitPlace place;
  if (edge == 0) {
    const Vec3d a = to_d(mesh_.positions[t[0]]), b = to_d(mesh_.positions[t[1]]),
                c = to_d(mesh_.positions[t[2]]);
    for (size_t i = 0; i < 3; ++i) place.base[i] = (a[i] + b[i] + c[i]) / 3.0;
    place.normal = unit_normal(mesh_, t);
    return place;
  }
  const uint32_t from = t[size_t(edge - 1)], to = t[size_t(edge % 3)];
  if (from == to) return corrupt_stream("reuse split: a degenerate edge");
  if (from < on_boundary_.size() && to < on_boundary_.size() && on_boundary_[from] &&
      on_boundary_[to])
    return corrupt_stream("reuse split: edge " + std::to_string(from) + "-" + std::to_string(to) +
                          " joins two boundary vertices");
  if (!indexed_) index_triangles();
  MC_ASSIGN_OR_RETURN(const auto own, edge_owners(from, to));
  MC_ASSIGN_OR_RETURN(const auto other, edge_owners(to, from));
  if (own.first != 1 || other.first != 1 || other.second == triangle)
    return corrupt_stream("reuse split: edge " + std::to_string(from) + "-" + std::to_string(to) +
                          " has not one triangle on each side");
  place.across = other.second;
  const Vec3d a = to_d(mesh_.positions[from]), b = to_d(mesh_.positions[to]);
  for (size_t i = 0; i < 3; ++i) place.base[i] = (a[i] + b[i]) / 2.0;
  const Vec3d n = unit_normal(mesh_, t), m = unit_normal(mesh_, mesh_.triangles[place.across]);
  place.normal = normalized({n[0] + m[0], n[1] + m[1], n[2] + m[2]});
  return place;
}

Status ReuseRefiner::apply(const ReuseSplit& split, double step, std::array<uint32_t, 3>* corners) {
  MC_ASSIGN_OR_RETURN(const SplitPlace place, place(split.triangle, split.edge));
  Vec3f p;
  const double d = double(split.offset) * step;
  for (size_t i = 0; i < 3; ++i) {
    p[i] = float(place.base[i] + d * place.normal[i]);
    if (!std::isfinite(p[i])) return corrupt_stream("reuse split: vertex is not finite");
  }
  const uint32_t f = split.triangle, h = uint32_t(mesh_.triangles.size());
  const Triangle t = mesh_.triangles[f];
  if (split.edge == 0) {  // (a, b, c) -> (a, b, v), (b, c, v), (c, a, v)
    const uint32_t v = uint32_t(mesh_.positions.size());
    mesh_.positions.push_back(p);
    const uint32_t a = t[0], b = t[1], c = t[2];
    if (corners) *corners = {a, b, c};
    mesh_.triangles[f] = {a, b, v};
    mesh_.triangles.push_back({b, c, v});
    mesh_.triangles.push_back({c, a, v});
    add_incidence(v, f);
    for (uint32_t x : {b, c, v}) add_incidence(x, h);
    for (uint32_t x : {c, a, v}) add_incidence(x, h + 1);
    return Status();
  }
  // (a, b, c) -> (a, v, c), (v, b, c); across, (b, a, d) -> (b, v, d), (v, a, d).
  const size_t i = size_t(split.edge - 1);
  const uint32_t a = t[i], b = t[(i + 1) % 3], c = t[(i + 2) % 3];
  const uint32_t g = place.across;
  const Triangle u = mesh_.triangles[g];
  size_t j = 0;
  while (j < 3 && !(u[j] == b && u[(j + 1) % 3] == a)) ++j;
  if (j == 3) return internal_error("reuse split: the triangle across lost its edge");
  const uint32_t dd = u[(j + 2) % 3];
  if (corners) *corners = {a, b, UINT32_MAX};
  const uint32_t v = uint32_t(mesh_.positions.size());
  mesh_.positions.push_back(p);
  mesh_.triangles[f] = {a, v, c};
  mesh_.triangles.push_back({v, b, c});
  mesh_.triangles[g] = {b, v, dd};
  mesh_.triangles.push_back({v, a, dd});
  add_incidence(v, f);
  add_incidence(v, g);
  for (uint32_t x : {v, b, c}) add_incidence(x, h);
  for (uint32_t x : {v, a, dd}) add_incidence(x, h + 1);
  return Status();
}

Status apply_reuse_splits(Mesh& mesh, std::span<const ReuseSplit> splits, double step,
                          uint64_t max_elements, std::span<const uint64_t> boundary,
                          std::vector<std::array<uint32_t, 3>>* corners) {
  if (splits.empty()) return Status();
  if (mesh.vertex_count() + splits.size() > max_elements ||
      mesh.triangle_count() + 2 * uint64_t(splits.size()) > max_elements)
    return limit_exceeded("reuse splits: more than " + std::to_string(max_elements) +
                          " vertices or triangles");
  mesh.positions.reserve(mesh.vertex_count() + splits.size());
  mesh.triangles.reserve(mesh.triangle_count() + 2 * splits.size());
  ReuseRefiner refiner(mesh, boundary);
  if (corners) corners->reserve(corners->size() + splits.size());
  for (const ReuseSplit& s : splits) {
    std::array<uint32_t, 3> c{};
    MC_RETURN_IF_ERROR(refiner.apply(s, step, &c));
    if (corners) corners->push_back(c);
  }
  return Status();
}

std::vector<uint8_t> encode_reuse_splits(std::span<const ReuseSplit> splits) {
  fmt::RangeEncoder coder;
  SplitModels m;
  int64_t previous = 0;
  for (const ReuseSplit& s : splits) {
    put_signed(coder, m.triangle, int64_t(s.triangle) - previous);
    const int high = s.edge >> 1 & 1, low = s.edge & 1;
    coder.encode_bit(m.kind_high, high);
    coder.encode_bit(m.kind_low[high], low);
    put_signed(coder, m.offset, s.offset);
    previous = s.triangle;
  }
  return coder.finish();
}

StatusOr<std::vector<ReuseSplit>> decode_reuse_splits(std::span<const uint8_t> bytes,
                                                      uint32_t count) {
  std::vector<ReuseSplit> splits(count);
  fmt::RangeDecoder coder(bytes);
  SplitModels m;
  int64_t previous = 0;
  for (ReuseSplit& s : splits) {
    MC_ASSIGN_OR_RETURN(const int64_t delta, get_signed(coder, m.triangle));
    const int high = coder.decode_bit(m.kind_high);
    const int low = coder.decode_bit(m.kind_low[high]);
    MC_ASSIGN_OR_RETURN(const int64_t offset, get_signed(coder, m.offset));
    const int64_t triangle = previous + delta;
    if (triangle < 0 || triangle > int64_t(UINT32_MAX) || offset < INT32_MIN || offset > INT32_MAX)
      return corrupt_stream("reuse splits: a split out of range");
    s = {uint32_t(triangle), uint8_t(2 * high + low), int32_t(offset)};
    previous = triangle;
  }
  MC_RETURN_IF_ERROR(coder.finish());
  return splits;
}

}  // namespace mc
