#include "codec/predicted_frame.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <string>

#include "codec/keyframe_codec.h"
#include "codec/label_coder.h"
#include "codec/region_flood.h"
#include "codec/residual_coder.h"
#include "codec/seam_fill.h"
#include "codec/seam_strip.h"
#include "format/bytes.h"
#include "format/compression.h"

namespace mc {
namespace {

using Vec3d = std::array<double, 3>;
constexpr uint32_t kNone = UINT32_MAX;
constexpr int kZstdLevel = 19;
// Payload Flags byte. Bit 0 (since 1.2): the residual deltas are range-coded with contexts
// (codec/residual_coder.h) instead of zstd-compressed ZigZag varints. Bit 1 (since 1.3): the
// remainder is a plain Draco mesh welded by position, after a Weld radius field. Bit 2 (since
// 1.4): the seam fill is derived by the decoder (codec/seam_fill.h), not coded in the
// remainder. Bit 3 (since 1.5): a Strip field before the remainder (codec/seam_strip.h). Bit 4
// (since 1.6): the labels are range-coded by their neighbours (codec/label_coder.h) instead of
// zstd-compressed runs. Bit 5 (since 1.7): the labels are which triangles are reused and the
// seeds of a flood over them (codec/region_flood.h). Bit 6 (since 1.8): a Splits field after
// the residuals (codec/reuse_split.h). Bit 7 is reserved.
constexpr uint8_t kFlagRangeCodedResiduals = 0x01;
constexpr uint8_t kFlagPositionWelds = 0x02;
constexpr uint8_t kFlagDerivedFill = 0x04;
constexpr uint8_t kFlagCodedStrip = 0x08;
constexpr uint8_t kFlagContextLabels = 0x10;
constexpr uint8_t kFlagFloodLabels = 0x20;
constexpr uint8_t kFlagReuseSplits = 0x40;
// Labels are coded by their neighbours (codec/label_coder.h) only where that saves at least a
// byte per this many reference triangles: decoding them costs 11-18 ns a triangle here
// (tvmc-collision, 5.9k triangles a frame: 64-106 us, `bench_residuals` column "lab dec",
// against about 500 us for a whole predicted frame), worth it for a frame of many patches
// (tvmc-collision: 270-430 bytes saved a frame, 1 byte per 15-30 triangles), not for one or two
// (3-100 bytes). Labels by a flood (codec/region_flood.h) go by the same rule against the form
// otherwise written: the mask and the flood cost 190-260 us a tvmc-collision frame where the
// neighbour coding costs 40-150 (`bench_residuals` columns "fld dec" and "lab dec").
constexpr size_t kTrianglesPerSavedLabelByte = 32;

// The flag bits a decoder of format 1.`minor` knows.
uint8_t known_flags(uint16_t minor) {
  uint8_t known = 0;
  if (minor >= kMinorRangeCodedResiduals) known |= kFlagRangeCodedResiduals;
  if (minor >= kMinorPositionWelds) known |= kFlagPositionWelds;
  if (minor >= kMinorDerivedFill) known |= kFlagDerivedFill;
  if (minor >= kMinorCodedStrip) known |= kFlagCodedStrip;
  if (minor >= kMinorContextLabels) known |= kFlagContextLabels;
  if (minor >= kMinorFloodLabels) known |= kFlagFloodLabels;
  if (minor >= kMinorReuseSplits) known |= kFlagReuseSplits;
  return known;
}

// The reused triangles in reference order, with canonical corners: the reused region as the
// decoder rebuilds it.
std::vector<Triangle> reused_triangles(const Mesh& reference, std::span<const uint32_t> labels,
                                       const ReuseLayout& layout) {
  std::vector<Triangle> out;
  out.reserve(size_t(std::count_if(labels.begin(), labels.end(), [](uint32_t l) { return l; })));
  for (size_t f = 0; f < labels.size(); ++f) {
    if (labels[f] == 0) continue;
    const Triangle& t = reference.triangles[f];
    out.push_back({layout.slot[t[0]], layout.slot[t[1]], layout.slot[t[2]]});
  }
  return out;
}

// The reused region's distinct edges between different vertices, each at its later canonical
// end: the earlier ends of vertex i are earlier[offsets[i]] .. earlier[offsets[i + 1] - 1]
// (in no particular order), and single[k] is nonzero when edge k occurs once among the
// reused triangles' edges (the region's boundary): kFromLater when that triangle has it from
// its later end to its earlier one, kFromEarlier the other way. The residual prediction, the
// weld rule and the fill rule all read it, so a predicted frame builds it once.
struct ReusedEdges {
  std::vector<uint32_t> offsets, earlier;
  std::vector<uint8_t> single;
  // The boundary edges, directed as their triangle has them, as (from << 32 | to) keys,
  // ascending: what the fill rule takes, and whose ends are the weld rule's candidates.
  std::vector<uint64_t> boundary;
  static constexpr uint8_t kFromLater = 1, kFromEarlier = 2;
};

// A counting sort by the later end, then duplicates counted by a marker: linear in the
// triangles (sorting every edge key took a fifth of a predicted frame's decoding).
ReusedEdges reused_edges(std::span<const Triangle> triangles, size_t vertices) {
  auto for_each_edge = [&](auto&& f) {
    for (const Triangle& t : triangles)
      for (int k = 0; k < 3; ++k) {
        const uint32_t a = t[size_t(k)], b = t[size_t((k + 1) % 3)];
        if (a != b && a < vertices && b < vertices) f(std::max(a, b), std::min(a, b), a > b);
      }
  };
  std::vector<uint32_t> start(vertices + 1, 0);
  for_each_edge([&](uint32_t later, uint32_t, bool) { ++start[later + 1]; });
  for (size_t i = 0; i < vertices; ++i) start[i + 1] += start[i];
  std::vector<uint32_t> items(start[vertices]);
  ReusedEdges out;
  out.single.resize(items.size());
  {
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    for_each_edge([&](uint32_t later, uint32_t earlier, bool from_later) {
      out.single[fill[later]] = from_later ? ReusedEdges::kFromLater : ReusedEdges::kFromEarlier;
      items[fill[later]++] = earlier;
    });
  }
  out.offsets.assign(vertices + 1, 0);
  // Per earlier end: the last vertex that met it (high half) and where that edge was kept.
  std::vector<uint64_t> seen(vertices, uint64_t(kNone) << 32);
  uint32_t kept = 0;
  for (uint32_t i = 0; i < vertices; ++i) {
    for (uint32_t k = start[i]; k < start[i + 1]; ++k) {
      const uint32_t j = items[k];
      if (uint32_t(seen[j] >> 32) == i) {
        out.single[uint32_t(seen[j])] = 0;
        continue;
      }
      seen[j] = uint64_t(i) << 32 | kept;
      out.single[kept] = out.single[k];  // the first occurrence's direction (k >= kept)
      items[kept++] = j;
    }
    out.offsets[i + 1] = kept;
    for (uint32_t k = out.offsets[i]; k < kept; ++k) {
      const uint64_t later = i, earlier = items[k];
      if (out.single[k] == ReusedEdges::kFromLater) out.boundary.push_back(later << 32 | earlier);
      if (out.single[k] == ReusedEdges::kFromEarlier) out.boundary.push_back(earlier << 32 | later);
    }
  }
  items.resize(kept);
  out.single.resize(kept);
  out.earlier = std::move(items);
  std::sort(out.boundary.begin(), out.boundary.end());
  return out;
}

// The weld rule's candidates: the ends of the boundary edges, ascending.
std::vector<uint32_t> boundary_vertices(std::span<const uint64_t> boundary) {
  std::vector<uint32_t> out;
  out.reserve(boundary.size() * 2);
  for (uint64_t k : boundary) out.push_back(uint32_t(k >> 32)), out.push_back(uint32_t(k));
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

// What a predicted frame derives from its reference and labels before it reads residuals.
struct ReusedRegion {
  ReuseLayout layout;
  std::vector<Triangle> triangles;  // reused_triangles()
  ReusedEdges edges;
};

ReusedRegion reused_region(const Mesh& reference, std::span<const uint32_t> labels) {
  ReusedRegion r;
  r.layout = reuse_layout(reference, labels);
  r.triangles = reused_triangles(reference, labels, r.layout);
  r.edges = reused_edges(r.triangles, r.layout.vertices.size());
  return r;
}

// The prediction's rounding: half away from zero.
int64_t rounded_mean(int64_t sum, int64_t n) {
  if (n == 0) return 0;
  return sum >= 0 ? (sum + n / 2) / n : -((-sum + n / 2) / n);
}

int64_t neighbour_mean(std::span<const uint32_t> offsets, std::span<const uint32_t> items,
                       std::span<const uint32_t> owner, std::span<const uint32_t> first,
                       std::span<const uint8_t> count, std::span<const int32_t> residuals,
                       uint32_t i, int c) {
  int64_t sum = 0, n = 0;
  for (uint32_t k = offsets[i]; k < offsets[i + 1]; ++k) {
    const uint32_t j = items[k];
    if (owner[j] != owner[i] || count[j] != count[i]) continue;
    sum += residuals[first[j] + uint32_t(c)];
    ++n;
  }
  return rounded_mean(sum, n);
}

// Prediction of residual component `c` of canonical vertex `i`: the rounded mean of the same
// component of its earlier neighbours with the same owner patch (0 when there are none).
struct ResidualPredictor {
  const ReuseLayout& layout;
  const ReusedEdges& nb;  // neighbours of other owners or modes are skipped where they are read
  const std::vector<uint32_t>& first;  // per canonical vertex: index of its first residual
  const std::vector<uint8_t>& count;   // per canonical vertex: residual count
  int64_t predict(std::span<const int32_t> residuals, uint32_t i, int c) const {
    return neighbour_mean(nb.offsets, nb.earlier, layout.owner, first, count, residuals, i, c);
  }
};

// Residual index layout: first residual and count per canonical vertex; total in *total.
void residual_slots(const ReuseLayout& layout, std::span<const PatchMotion> patches,
                    std::vector<uint32_t>& first, std::vector<uint8_t>& count, uint64_t* total) {
  const size_t n = layout.vertices.size();
  first.resize(n);
  count.resize(n);
  uint64_t at = 0;
  for (size_t i = 0; i < n; ++i) {
    first[i] = uint32_t(at);
    count[i] = uint8_t(residual_count(patches[layout.owner[i]].mode));
    at += count[i];
  }
  *total = at;
}

// Labels as (label, run) pairs over the reference triangles.
std::vector<uint8_t> encode_labels(std::span<const uint32_t> labels) {
  fmt::ByteWriter w;
  for (size_t i = 0; i < labels.size();) {
    size_t j = i;
    while (j < labels.size() && labels[j] == labels[i]) ++j;
    w.put_varint(labels[i]);
    w.put_varint(j - i);
    i = j;
  }
  return w.take();
}

Status decode_labels(std::span<const uint8_t> bytes, size_t triangles, uint32_t patches,
                     std::vector<uint32_t>& labels) {
  fmt::ByteReader r(bytes);
  labels.clear();
  labels.reserve(triangles);
  while (!r.at_end()) {
    MC_ASSIGN_OR_RETURN(const uint32_t label, r.read_varint32());
    MC_ASSIGN_OR_RETURN(const uint64_t run, r.read_varint());
    if (label > patches)
      return corrupt_stream("predicted frame: label " + std::to_string(label) + " but " +
                            std::to_string(patches) + " patches");
    if (run == 0 || run > triangles - labels.size())
      return corrupt_stream("predicted frame: label runs do not cover the " +
                            std::to_string(triangles) + " reference triangles");
    labels.insert(labels.end(), size_t(run), label);
  }
  if (labels.size() != triangles)
    return corrupt_stream("predicted frame: labels cover " + std::to_string(labels.size()) +
                          " of " + std::to_string(triangles) + " reference triangles");
  return Status();
}

Status put_section(fmt::ByteWriter& w, std::span<const uint8_t> raw) {
  if (raw.empty()) {
    w.put_varint(0);
    return Status();
  }
  MC_ASSIGN_OR_RETURN(std::vector<uint8_t> packed, fmt::zstd_compress(raw, kZstdLevel));
  w.put_varint(packed.size());
  w.put_bytes(packed);
  return Status();
}

StatusOr<std::vector<uint8_t>> read_section(fmt::ByteReader& r, uint64_t max_output,
                                            const char* name) {
  MC_ASSIGN_OR_RETURN(const uint64_t size, r.read_varint());
  if (size > r.remaining())
    return corrupt_stream(std::string("predicted frame: ") + name +
                          " section runs past the payload");
  MC_ASSIGN_OR_RETURN(auto bytes, r.read_bytes(size));
  if (size == 0) return std::vector<uint8_t>();
  auto raw = fmt::zstd_decompress(bytes, max_output);
  if (!raw.ok()) return raw.status().with_context(std::string("predicted frame ") + name);
  return raw;
}

// The context of the delta of residual component `c` of canonical vertex `i`: from the deltas
// of the earlier neighbours its prediction averages (the same neighbours, the same filter).
ResidualContext delta_context(const ResidualPredictor& p, std::span<const int64_t> deltas,
                              uint32_t i, int c) {
  uint64_t n = 0, nonzero = 0;
  int64_t sum = 0;  // |delta| < 2^32 and fewer than 2^31 neighbours: no overflow
  for (uint32_t k = p.nb.offsets[i]; k < p.nb.offsets[i + 1]; ++k) {
    const uint32_t j = p.nb.earlier[k];
    if (p.layout.owner[j] != p.layout.owner[i] || p.count[j] != p.count[i]) continue;
    const int64_t d = deltas[p.first[j] + uint32_t(c)];
    ++n;
    nonzero += d != 0;
    sum += d;
  }
  return make_residual_context(p.count[i] == 3 ? 1 + c : 0, n, nonzero, sum);
}

// The range-coded residual section (format 1.2): the deltas, in canonical order.
std::vector<uint8_t> encode_range_residuals(const ResidualPredictor& p,
                                            std::span<const int64_t> deltas) {
  ResidualEncoder enc;
  for (uint32_t i = 0; i < p.layout.vertices.size(); ++i)
    for (int c = 0; c < p.count[i]; ++c)
      enc.put(deltas[p.first[i] + uint32_t(c)], delta_context(p, deltas, i, c));
  return enc.finish();
}

Status decode_range_residuals(std::span<const uint8_t> bytes, const ResidualPredictor& p,
                              std::vector<int32_t>& residuals) {
  if (residuals.empty()) {
    if (!bytes.empty())
      return corrupt_stream("predicted frame: " + std::to_string(bytes.size()) +
                            " residual bytes but no residuals");
    return Status();
  }
  std::vector<int64_t> deltas(residuals.size());
  ResidualDecoder dec(bytes);
  for (uint32_t i = 0; i < p.layout.vertices.size(); ++i)
    for (int c = 0; c < p.count[i]; ++c) {
      // The context and the prediction read the same neighbours: one pass (delta_context()
      // and neighbour_mean() in one).
      uint64_t n = 0, nonzero = 0;
      int64_t delta_sum = 0, sum = 0;
      for (uint32_t k = p.nb.offsets[i]; k < p.nb.offsets[i + 1]; ++k) {
        const uint32_t j = p.nb.earlier[k];
        if (p.layout.owner[j] != p.layout.owner[i] || p.count[j] != p.count[i]) continue;
        const uint32_t at = p.first[j] + uint32_t(c);
        ++n;
        nonzero += deltas[at] != 0;
        delta_sum += deltas[at];
        sum += residuals[at];
      }
      const int64_t prediction = rounded_mean(sum, int64_t(n));
      auto d = dec.get(make_residual_context(p.count[i] == 3 ? 1 + c : 0, n, nonzero, delta_sum));
      if (!d.ok()) return d.status().with_context("predicted frame residuals");
      const int64_t v = *d + prediction;
      if (v < INT32_MIN || v > INT32_MAX)
        return corrupt_stream("predicted frame: residual out of range");
      deltas[p.first[i] + uint32_t(c)] = *d;
      residuals[p.first[i] + uint32_t(c)] = int32_t(v);
    }
  const Status s = dec.finish();
  return s.with_context("predicted frame residuals");
}

// The zstd residual section (format 1.1): ZigZag varints of the deltas, in canonical order.
Status decode_zstd_residuals(fmt::ByteReader& r, uint64_t total, const ResidualPredictor& p,
                             std::vector<int32_t>& residuals) {
  MC_ASSIGN_OR_RETURN(auto bytes, read_section(r, 10 * total + 10, "residuals"));
  fmt::ByteReader rr(bytes);
  for (uint32_t i = 0; i < p.layout.vertices.size(); ++i)
    for (int c = 0; c < p.count[i]; ++c) {
      MC_ASSIGN_OR_RETURN(const int64_t d, rr.read_svarint());
      const int64_t v = d + p.predict(residuals, i, c);
      if (v < INT32_MIN || v > INT32_MAX)
        return corrupt_stream("predicted frame: residual out of range");
      residuals[p.first[i] + uint32_t(c)] = int32_t(v);
    }
  if (!rr.at_end()) return corrupt_stream("predicted frame: bytes after the last residual");
  return Status();
}

// The remainder's Draco mesh: with its weld attribute, or (position welds) positions only.
StatusOr<LabelledMesh> decode_remainder(const PredictedFrame& frame, uint64_t max_elements) {
  if (frame.weld_radius == 0) return decode_labelled_mesh(frame.remainder, max_elements);
  MC_ASSIGN_OR_RETURN(Mesh mesh, decode_keyframe(frame.remainder, max_elements));
  LabelledMesh out;
  out.mesh = std::move(mesh);
  return out;
}

Vec3d to_d(const Vec3f& p) { return {double(p[0]), double(p[1]), double(p[2])}; }

// Squared distance in the weld rule's order of evaluation.
double distance2(const Vec3f& p, const Vec3f& q) {
  const double dx = double(p[0]) - double(q[0]), dy = double(p[1]) - double(q[1]),
               dz = double(p[2]) - double(q[2]);
  return dx * dx + dy * dy + dz * dz;
}

// The weld grid: cubes of side r, each coordinate clamped to the int32 range (clamping keeps
// every candidate within r of a point in the 27 cells around the point's cell).
using WeldCell = std::array<int64_t, 3>;
constexpr double kCellMin = -2147483648.0, kCellMax = 2147483647.0;
WeldCell weld_cell(const Vec3f& p, double radius) {
  WeldCell c;
  for (int a = 0; a < 3; ++a)
    c[size_t(a)] =
        int64_t(std::clamp(std::floor(double(p[size_t(a)]) / radius), kCellMin, kCellMax));
  return c;
}

// A remainder as the decoder joins it to the reused region, independent of Draco's point
// order: each corner a welded reused vertex {1, canonical index} or a new vertex {0, position
// bits}; each triangle turned to start at its least corner (orientation kept), all sorted;
// then the new vertices, sorted.
using WeldCorner = std::array<uint32_t, 4>;
struct WeldedShape {
  std::vector<std::array<WeldCorner, 3>> triangles;
  std::vector<WeldCorner> new_vertices;
  bool operator==(const WeldedShape&) const = default;
};

WeldedShape welded_shape(const Mesh& mesh, std::span<const uint32_t> weld) {
  auto corner = [&](uint32_t v) -> WeldCorner {
    if (weld[v] != 0) return {1, weld[v] - 1, 0, 0};
    const Vec3f& p = mesh.positions[v];
    return {0, std::bit_cast<uint32_t>(p[0]), std::bit_cast<uint32_t>(p[1]),
            std::bit_cast<uint32_t>(p[2])};
  };
  WeldedShape shape;
  shape.triangles.reserve(mesh.triangle_count());
  for (const Triangle& t : mesh.triangles) {
    std::array<WeldCorner, 3> c{corner(t[0]), corner(t[1]), corner(t[2])};
    std::rotate(c.begin(), std::min_element(c.begin(), c.end()), c.end());
    shape.triangles.push_back(c);
  }
  std::sort(shape.triangles.begin(), shape.triangles.end());
  for (uint32_t v = 0; v < mesh.vertex_count(); ++v)
    if (weld[v] == 0) shape.new_vertices.push_back(corner(v));
  std::sort(shape.new_vertices.begin(), shape.new_vertices.end());
  return shape;
}

}  // namespace

Status check_payload_flags(uint8_t flags, uint16_t stream_minor, uint16_t decoder_minor) {
  const uint8_t known = known_flags(decoder_minor);
  if ((flags & ~known) != 0) {
    const std::string what = "predicted frame: unknown payload flags " + std::to_string(flags);
    if (stream_minor > decoder_minor)
      return unsupported_version(what + " in a format 1." + std::to_string(stream_minor) +
                                 " stream (this decoder reads format 1." +
                                 std::to_string(decoder_minor) + ")");
    return corrupt_stream(what + " (reserved bits set)");
  }
  // A known bit in a stream older than the bit (its writers never set it).
  const uint8_t allowed = known_flags(stream_minor);
  if ((flags & ~allowed) != 0) {
    struct Bit {
      uint8_t flag;
      const char* what;
      uint16_t minor;
    };
    static constexpr Bit kBits[] = {
        {kFlagRangeCodedResiduals, "range-coded residuals", kMinorRangeCodedResiduals},
        {kFlagPositionWelds, "position welds", kMinorPositionWelds},
        {kFlagDerivedFill, "a derived fill", kMinorDerivedFill},
        {kFlagCodedStrip, "a coded strip", kMinorCodedStrip},
        {kFlagContextLabels, "context-coded labels", kMinorContextLabels},
        {kFlagFloodLabels, "labels by a flood", kMinorFloodLabels},
        {kFlagReuseSplits, "reuse splits", kMinorReuseSplits}};
    for (const Bit& b : kBits)
      if ((flags & ~allowed & b.flag) != 0)
        return corrupt_stream(std::string("predicted frame: ") + b.what + " in a format 1." +
                              std::to_string(stream_minor) + " stream (format 1." +
                              std::to_string(b.minor) + " or later needed)");
  }
  return Status();
}

double weld_radius(double step, uint32_t units) {
  return double(units) * step / double(1 << kWeldRadiusBits);
}

std::vector<uint32_t> weld_candidates(std::span<const Triangle> reused_triangles,
                                      size_t reused_vertices) {
  return boundary_vertices(reused_edges(reused_triangles, reused_vertices).boundary);
}

namespace {

// The search of the weld rule: `weld` (all 0) gets each point's nearest candidate within
// `radius`, comparing each point with the candidates of the 27 cells around its cell.
Status nearest_candidates(const Mesh& reused, std::span<const uint32_t> candidates,
                          std::span<const Vec3f> points, double radius,
                          std::vector<uint32_t>& weld) {
  if (candidates.empty()) return Status();
  if (!(radius > 0.0) || !std::isfinite(radius))
    return corrupt_stream("predicted frame: weld radius is not positive");
  auto same = [](const WeldCell& a, const WeldCell& b) {
    return a[0] == b[0] && a[1] == b[1] && a[2] == b[2];
  };
  auto hash = [](const WeldCell& c) {  // neighbouring cells spread over the table
    uint64_t h = uint64_t(c[0]) * 0x9e3779b97f4a7c15ULL + uint64_t(c[1]) * 0xc2b2ae3d27d4eb4fULL +
                 uint64_t(c[2]) * 0x165667b19e3779f9ULL;
    h ^= h >> 32;
    h *= 0xd6e8feb86659fd93ULL;
    return h ^ (h >> 32);
  };
  auto in_range = [](const WeldCell& c) {
    return std::all_of(c.begin(), c.end(),
                       [](int64_t x) { return x >= int64_t(kCellMin) && x <= int64_t(kCellMax); });
  };
  auto for_each_neighbour = [&](const WeldCell& home, auto&& f) {
    for (int64_t dx = -1; dx <= 1; ++dx)
      for (int64_t dy = -1; dy <= 1; ++dy)
        for (int64_t dz = -1; dz <= 1; ++dz) {
          const WeldCell cell{home[0] + dx, home[1] + dy, home[2] + dz};
          if (in_range(cell) && !f(cell)) return;
        }
  };
  // Candidates sorted by cell, then index: a cell's candidates are one range of `grid`.
  std::vector<std::pair<WeldCell, uint32_t>> grid;
  grid.reserve(candidates.size());
  for (uint32_t c : candidates) grid.push_back({weld_cell(reused.positions[c], radius), c});
  std::sort(grid.begin(), grid.end());
  // Each occupied cell's range, found by open addressing.
  struct Slot {
    WeldCell cell;
    uint32_t begin = 0, end = 0;  // end == 0: empty
  };
  size_t table_size = 16;
  while (table_size < 2 * grid.size()) table_size *= 2;
  std::vector<Slot> table(table_size);
  auto slot_of = [&](const WeldCell& c) {
    size_t k = size_t(hash(c)) & (table_size - 1);
    while (table[k].end != 0 && !same(table[k].cell, c)) k = (k + 1) & (table_size - 1);
    return k;
  };
  // Two filters (bit sets over the hash): the cells near some candidate, where each candidate
  // marks the 27 cells around its own, so that a point whose cell is unmarked (most points of
  // a remainder lie far from its seam) is skipped after one test; and the occupied cells, so
  // that the other points look up only those of their 27 cells that may hold a candidate.
  // A filter only skips work, so its size is capped (8 MB each): past that, more points look
  // further, with the same result.
  size_t filter_bits = 64;
  while (filter_bits < 8 * 27 * grid.size() && filter_bits < (size_t(1) << 26)) filter_bits *= 2;
  std::vector<uint64_t> near(filter_bits / 64, 0), occupied(filter_bits / 64, 0);
  auto filter_bit = [&](const WeldCell& c) { return size_t(hash(c) >> 7) & (filter_bits - 1); };
  auto set = [](std::vector<uint64_t>& bits, size_t bit) {
    bits[bit / 64] |= uint64_t(1) << (bit % 64);
  };
  auto test = [](const std::vector<uint64_t>& bits, size_t bit) {
    return (bits[bit / 64] >> (bit % 64) & 1) != 0;
  };
  for (uint32_t b = 0; b < grid.size();) {
    uint32_t e = b;
    while (e < grid.size() && same(grid[e].first, grid[b].first)) ++e;
    table[slot_of(grid[b].first)] = Slot{grid[b].first, b, e};
    set(occupied, filter_bit(grid[b].first));
    for_each_neighbour(grid[b].first, [&](const WeldCell& cell) {
      set(near, filter_bit(cell));
      return true;
    });
    b = e;
  }
  const double r2 = radius * radius;
  const uint64_t budget = kWeldWorkFactor * (uint64_t(points.size()) + candidates.size());
  uint64_t work = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const WeldCell home = weld_cell(points[i], radius);
    if (!test(near, filter_bit(home))) continue;
    double best_d2 = r2;
    uint32_t best = kNone;
    bool over = false;
    for_each_neighbour(home, [&](const WeldCell& cell) {
      if (!test(occupied, filter_bit(cell))) return true;
      const Slot& slot = table[slot_of(cell)];
      for (auto it = grid.begin() + slot.begin; it != grid.begin() + slot.end; ++it) {
        if (++work > budget) {
          over = true;
          return false;
        }
        const double d2 = distance2(points[i], reused.positions[it->second]);
        if (d2 < best_d2 || (d2 == best_d2 && it->second < best)) {
          best_d2 = d2;
          best = it->second;
        }
      }
      return true;
    });
    if (over)
      return limit_exceeded("predicted frame: the weld search needs more than " +
                            std::to_string(budget) + " comparisons");
    if (best != kNone) weld[i] = best + 1;
  }
  return Status();
}

// weld_by_position() with the candidates known.
StatusOr<std::vector<uint32_t>> weld_to_candidates(const Mesh& reused,
                                                   std::span<const uint32_t> candidates,
                                                   std::span<const Vec3f> points, double radius,
                                                   std::span<const WeldException> exceptions) {
  std::vector<uint32_t> weld(points.size(), 0);
  for (const Vec3f& p : points)
    for (float c : p)
      if (!std::isfinite(c))
        return corrupt_stream("predicted frame: remainder vertex is not finite");
  MC_RETURN_IF_ERROR(nearest_candidates(reused, candidates, points, radius, weld));
  for (const WeldException& e : exceptions) {
    if (e.point >= points.size() || e.value > reused.vertex_count())
      return corrupt_stream("predicted frame: weld exception (" + std::to_string(e.point) + ", " +
                            std::to_string(e.value) + ") for " + std::to_string(points.size()) +
                            " points and " + std::to_string(reused.vertex_count()) +
                            " reused vertices");
    weld[e.point] = e.value;
  }
  return weld;
}

}  // namespace

StatusOr<std::vector<uint32_t>> weld_by_position(const Mesh& reused, std::span<const Vec3f> points,
                                                 double radius,
                                                 std::span<const WeldException> exceptions) {
  return weld_to_candidates(reused, weld_candidates(reused.triangles, reused.vertex_count()),
                            points, radius, exceptions);
}

namespace {

// A point as Draco's order cannot change it: its position, then the positions of the other
// corners of each of its triangles (in order), sorted.
using PointSignature = std::pair<Vec3f, std::vector<std::array<Vec3f, 2>>>;
std::vector<PointSignature> point_signatures(const Mesh& mesh) {
  std::vector<PointSignature> out(mesh.vertex_count());
  for (size_t v = 0; v < out.size(); ++v) out[v].first = mesh.positions[v];
  for (const Triangle& t : mesh.triangles)
    for (int k = 0; k < 3; ++k)
      out[t[size_t(k)]].second.push_back(
          {mesh.positions[t[size_t((k + 1) % 3)]], mesh.positions[t[size_t((k + 2) % 3)]]});
  for (PointSignature& s : out) std::sort(s.second.begin(), s.second.end());
  return out;
}

// The bytes of a payload's weld fields: radius, exception count, and (gap, value) pairs.
size_t weld_field_bytes(uint32_t radius, std::span<const WeldException> exceptions) {
  size_t n = fmt::varint_size(radius) + fmt::varint_size(exceptions.size());
  uint64_t next = 0;
  for (const WeldException& e : exceptions) {
    n += fmt::varint_size(e.point - next) + fmt::varint_size(e.value);
    next = uint64_t(e.point) + 1;
  }
  return n;
}

// The smallest radius (units) whose square is at least `d2`, or 0 past kMaxWeldRadius.
uint32_t radius_units(double d2, double step) {
  const double units = std::max(1.0, std::ceil(std::sqrt(d2) / weld_radius(step, 1)));
  if (!(units <= double(kMaxWeldRadius))) return 0;
  uint32_t u = uint32_t(units);
  while (u < kMaxWeldRadius && weld_radius(step, u) * weld_radius(step, u) < d2) ++u;
  return weld_radius(step, u) * weld_radius(step, u) < d2 ? 0 : u;
}

}  // namespace

StatusOr<WeldedRemainder> encode_welded_remainder(const Mesh& mesh, std::span<const uint32_t> weld,
                                                  const Mesh& reused, double step,
                                                  const KeyframeSettings& settings) {
  WeldedRemainder out;
  MC_ASSIGN_OR_RETURN(out.bytes, encode_labelled_mesh(mesh, weld, settings));
  if (out.bytes.empty() || !(step > 0.0)) return out;
  MC_ASSIGN_OR_RETURN(std::vector<uint8_t> plain, encode_keyframe(mesh, settings));
  if (plain.size() >= out.bytes.size()) return out;
  // What the attribute form decodes to, and the plain mesh as decoded: the same quantized
  // points and triangles in another order (the attribute changes Draco's traversal). Each
  // plain point's intended value is that of the attribute form's point with its signature;
  // where that is ambiguous, no exceptions, and the rule must be exact.
  MC_ASSIGN_OR_RETURN(LabelledMesh want, decode_labelled_mesh(out.bytes));
  MC_ASSIGN_OR_RETURN(Mesh got, decode_keyframe(plain));
  const std::vector<PointSignature> want_sig = point_signatures(want.mesh);
  const std::vector<PointSignature> got_sig = point_signatures(got);
  std::map<PointSignature, uint32_t> value_of;
  bool same_points = got.vertex_count() == want.mesh.vertex_count();
  for (size_t i = 0; i < want.values.size() && same_points; ++i) {
    auto [it, inserted] = value_of.emplace(want_sig[i], want.values[i]);
    same_points = inserted || it->second == want.values[i];
  }
  std::vector<uint32_t> intended(got.vertex_count(), 0);
  for (size_t i = 0; i < got.vertex_count() && same_points; ++i) {
    auto it = value_of.find(got_sig[i]);
    same_points = it != value_of.end();
    if (same_points) intended[i] = it->second;
  }
  std::vector<double> welded_d2;  // of the welded points from their reused vertices
  for (size_t i = 0; i < want.values.size(); ++i) {
    const uint32_t w = want.values[i];
    if (w == 0) continue;
    if (w > reused.vertex_count())
      return internal_error("remainder welded past the reused vertices");
    welded_d2.push_back(distance2(want.mesh.positions[i], reused.positions[w - 1]));
  }
  std::sort(welded_d2.begin(), welded_d2.end());
  // Radii that cover a share of the welded points (the rest become exceptions); the one whose
  // weld fields are the smallest wins, the smaller radius on a tie.
  std::vector<uint32_t> radii;
  for (double share : {0.5, 0.75, 0.9, 0.97, 1.0}) {
    const size_t k =
        welded_d2.empty() ? 0 : size_t(std::ceil(share * double(welded_d2.size()))) - 1;
    const uint32_t u = radius_units(welded_d2.empty() ? 0.0 : welded_d2[k], step);
    if (u != 0 && std::find(radii.begin(), radii.end(), u) == radii.end()) radii.push_back(u);
  }
  std::sort(radii.begin(), radii.end());
  const auto wanted_shape = welded_shape(want.mesh, want.values);
  size_t best_bytes = out.bytes.size();
  for (uint32_t u : radii) {
    auto values = weld_by_position(reused, got.positions, weld_radius(step, u));
    if (!values.ok()) continue;  // over the work cap
    std::vector<WeldException> exceptions;
    if (same_points) {
      for (uint32_t i = 0; i < values->size(); ++i)
        if ((*values)[i] != intended[i]) exceptions.push_back({i, intended[i]});
    } else if (welded_shape(got, *values) != wanted_shape) {
      continue;
    }
    const size_t bytes = plain.size() + weld_field_bytes(u, exceptions);
    if (bytes >= best_bytes) continue;
    // The decoder's result (the search's, then the exceptions) is the attribute form's mesh.
    std::vector<uint32_t> decoded = std::move(*values);
    for (const WeldException& e : exceptions) decoded[e.point] = e.value;
    if (welded_shape(got, decoded) != wanted_shape) continue;
    best_bytes = bytes;
    out.weld_radius = u;
    out.weld_exceptions = std::move(exceptions);
  }
  if (out.weld_radius != 0) out.bytes = std::move(plain);
  return out;
}

DecodedFrame keyframe_state(Mesh mesh) {
  DecodedFrame f;
  const size_t n = mesh.vertex_count();
  f.mesh = std::move(mesh);
  f.vertex_ids.resize(n);
  for (size_t i = 0; i < n; ++i) f.vertex_ids[i] = uint32_t(i);
  f.next_id = n;
  f.source_vertex.assign(n, DecodedFrame::kNoSource);
  return f;
}

int residual_count(ResidualMode mode) {
  switch (mode) {
    case ResidualMode::kNone:
      return 0;
    case ResidualMode::kNormal:
      return 1;
    case ResidualMode::kVector:
      return 3;
  }
  return 0;
}

ReuseLayout reuse_layout(const Mesh& reference, std::span<const uint32_t> labels) {
  ReuseLayout layout;
  const size_t nv = reference.vertex_count();
  std::vector<uint32_t> owner(nv, kNone);
  for (size_t f = 0; f < labels.size() && f < reference.triangle_count(); ++f) {
    if (labels[f] == 0) continue;
    for (uint32_t v : reference.triangles[f]) owner[v] = std::min(owner[v], labels[f] - 1);
  }
  layout.slot.assign(nv, kNone);
  for (uint32_t v = 0; v < nv; ++v) {
    if (owner[v] == kNone) continue;
    layout.slot[v] = uint32_t(layout.vertices.size());
    layout.vertices.push_back(v);
    layout.owner.push_back(owner[v]);
  }
  return layout;
}

double residual_step(const Mesh& reference, int quantization_bits) {
  if (quantization_bits < 1 || quantization_bits > 30) return 0.0;
  const Box3f box = bounding_box(reference);
  if (!box.valid()) return 0.0;
  double extent = 0.0;
  for (int a = 0; a < 3; ++a) extent = std::max(extent, double(box.max[a]) - double(box.min[a]));
  if (extent <= 0.0) extent = 1.0;
  return extent / double((uint64_t(1) << quantization_bits) - 1);
}

std::vector<std::array<double, 3>> reference_normals(const Mesh& reference) {
  std::vector<Vec3d> n(reference.vertex_count(), Vec3d{0, 0, 0});
  for (const Triangle& t : reference.triangles) {
    const Vec3d a = to_d(reference.positions[t[0]]), b = to_d(reference.positions[t[1]]),
                c = to_d(reference.positions[t[2]]);
    const Vec3d e1{b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const Vec3d e2{c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const Vec3d cr{e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                   e1[0] * e2[1] - e1[1] * e2[0]};
    for (uint32_t v : t)
      for (int k = 0; k < 3; ++k) n[v][size_t(k)] += cr[size_t(k)];
  }
  for (Vec3d& v : n) {
    const double len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (len > 0.0) {
      v[0] /= len;
      v[1] /= len;
      v[2] /= len;
    } else {
      v = {0, 0, 0};
    }
  }
  return n;
}

std::array<double, 3> RigidMotion::rotate(const std::array<double, 3>& v) const {
  const auto& r = rotation;
  return {r[0] * v[0] + r[1] * v[1] + r[2] * v[2], r[3] * v[0] + r[4] * v[1] + r[5] * v[2],
          r[6] * v[0] + r[7] * v[1] + r[8] * v[2]};
}

std::array<double, 3> RigidMotion::apply(const std::array<double, 3>& p) const {
  const Vec3d q = rotate(p);
  return {q[0] + translation[0], q[1] + translation[1], q[2] + translation[2]};
}

RigidMotion dequantize_motion(const PatchMotion& motion, double step) {
  const double s = 1.0 / double(1 << kRotationBits);
  double x = motion.rotation[0] * s, y = motion.rotation[1] * s, z = motion.rotation[2] * s;
  double w2 = 1.0 - x * x - y * y - z * z;
  double w = w2 > 0.0 ? std::sqrt(w2) : 0.0;
  const double len = std::sqrt(w * w + x * x + y * y + z * z);
  if (len > 0.0) {
    w /= len;
    x /= len;
    y /= len;
    z /= len;
  } else {
    w = 1.0;
  }
  RigidMotion m;
  m.rotation = {1 - 2 * (y * y + z * z), 2 * (x * y - z * w),     2 * (x * z + y * w),
                2 * (x * y + z * w),     1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
                2 * (x * z - y * w),     2 * (y * z + x * w),     1 - 2 * (x * x + y * y)};
  const double ts = step / double(1 << kTranslationBits);
  for (int a = 0; a < 3; ++a) m.translation[size_t(a)] = motion.translation[size_t(a)] * ts;
  return m;
}

StatusOr<PatchMotion> quantize_motion(const std::array<double, 9>& r,
                                      const std::array<double, 3>& translation, double step,
                                      ResidualMode mode) {
  // Shepperd's method for the quaternion of a rotation matrix.
  double w, x, y, z;
  const double tr = r[0] + r[4] + r[8];
  if (tr > 0) {
    const double s = std::sqrt(tr + 1.0) * 2;
    w = 0.25 * s, x = (r[7] - r[5]) / s, y = (r[2] - r[6]) / s, z = (r[3] - r[1]) / s;
  } else if (r[0] > r[4] && r[0] > r[8]) {
    const double s = std::sqrt(1.0 + r[0] - r[4] - r[8]) * 2;
    w = (r[7] - r[5]) / s, x = 0.25 * s, y = (r[1] + r[3]) / s, z = (r[2] + r[6]) / s;
  } else if (r[4] > r[8]) {
    const double s = std::sqrt(1.0 + r[4] - r[0] - r[8]) * 2;
    w = (r[2] - r[6]) / s, x = (r[1] + r[3]) / s, y = 0.25 * s, z = (r[5] + r[7]) / s;
  } else {
    const double s = std::sqrt(1.0 + r[8] - r[0] - r[4]) * 2;
    w = (r[3] - r[1]) / s, x = (r[2] + r[6]) / s, y = (r[5] + r[7]) / s, z = 0.25 * s;
  }
  if (!std::isfinite(w + x + y + z)) return invalid_argument("rotation is not finite");
  if (w < 0) w = -w, x = -x, y = -y, z = -z;
  const double len = std::sqrt(w * w + x * x + y * y + z * z);
  PatchMotion m;
  m.mode = mode;
  const double rs = double(1 << kRotationBits) / len;
  m.rotation = {int32_t(std::lround(x * rs)), int32_t(std::lround(y * rs)),
                int32_t(std::lround(z * rs))};
  const double ts = double(1 << kTranslationBits) / step;
  for (int a = 0; a < 3; ++a) {
    const double q = std::round(translation[size_t(a)] * ts);
    if (!(std::abs(q) < 2147483647.0)) return invalid_argument("translation does not fit");
    m.translation[size_t(a)] = int32_t(q);
  }
  return m;
}

uint16_t predicted_payload_minor(std::span<const uint8_t> payload) {
  const uint8_t flags = payload.empty() ? 0 : payload[0];
  if ((flags & kFlagReuseSplits) != 0) return kMinorReuseSplits;
  if ((flags & kFlagFloodLabels) != 0) return kMinorFloodLabels;
  if ((flags & kFlagContextLabels) != 0) return kMinorContextLabels;
  if ((flags & kFlagCodedStrip) != 0) return kMinorCodedStrip;
  if ((flags & kFlagDerivedFill) != 0) return kMinorDerivedFill;
  if ((flags & kFlagPositionWelds) != 0) return kMinorPositionWelds;
  return (flags & kFlagRangeCodedResiduals) != 0 ? kMinorRangeCodedResiduals : 1;
}

StatusOr<std::vector<uint8_t>> serialize_predicted_frame(const PredictedFrame& frame,
                                                         const Mesh& reference,
                                                         ResidualCoding coding,
                                                         LabelCoding label_coding) {
  if (frame.labels.size() != reference.triangle_count())
    return invalid_argument("predicted frame: one label per reference triangle needed");
  for (uint32_t l : frame.labels)
    if (l > frame.patches.size()) return invalid_argument("predicted frame: label out of range");
  if (frame.weld_radius > kMaxWeldRadius || (frame.weld_radius != 0 && frame.remainder.empty()) ||
      (frame.weld_radius == 0 && !frame.weld_exceptions.empty()))
    return invalid_argument("predicted frame: weld radius " + std::to_string(frame.weld_radius) +
                            " and " + std::to_string(frame.weld_exceptions.size()) +
                            " exceptions for a remainder of " +
                            std::to_string(frame.remainder.size()) + " bytes");
  for (size_t k = 1; k < frame.weld_exceptions.size(); ++k)
    if (frame.weld_exceptions[k].point <= frame.weld_exceptions[k - 1].point)
      return invalid_argument("predicted frame: weld exceptions not ascending by point");
  if ((frame.strip_triangles == 0) != frame.strip.empty())
    return invalid_argument("predicted frame: " + std::to_string(frame.strip_triangles) +
                            " strip triangles in " + std::to_string(frame.strip.size()) + " bytes");
  const ReusedRegion region = reused_region(reference, frame.labels);
  const ReuseLayout& layout = region.layout;
  if (frame.splits.size() > region.triangles.size())
    return invalid_argument("predicted frame: " + std::to_string(frame.splits.size()) +
                            " splits of " + std::to_string(region.triangles.size()) +
                            " reused triangles");
  std::vector<uint32_t> first;
  std::vector<uint8_t> count;
  uint64_t total = 0;
  residual_slots(layout, frame.patches, first, count, &total);
  if (total != frame.residuals.size())
    return invalid_argument("predicted frame: " + std::to_string(frame.residuals.size()) +
                            " residuals, the layout needs " + std::to_string(total));
  const ResidualPredictor predictor{layout, region.edges, first, count};

  fmt::ByteWriter w;
  const bool range = coding == ResidualCoding::kRange;
  // The labels: zstd runs (format 1.1) or, in a range-coded payload where that saves enough,
  // coded by their neighbours (format 1.6); or the frame's seeds and which triangles are
  // reused (format 1.7) where the seeds' flood gives back the labels and that is smaller.
  fmt::ByteWriter label_field;
  MC_RETURN_IF_ERROR(put_section(label_field, encode_labels(frame.labels)));
  bool context_labels = false, flooded = false;
  if (range && label_coding == LabelCoding::kSmallest) {
    const std::vector<uint8_t> coded =
        encode_context_labels(reference.triangles, frame.labels, uint32_t(frame.patches.size()));
    fmt::ByteWriter field;
    field.put_varint(coded.size());
    field.put_bytes(coded);
    const size_t saved =
        label_field.bytes().size() - std::min(label_field.bytes().size(), field.bytes().size());
    if (saved * kTrianglesPerSavedLabelByte >= reference.triangle_count() && saved > 0) {
      label_field = std::move(field);
      context_labels = true;
    }
    std::optional<std::vector<uint8_t>> flood;
    if (!frame.seeds.empty())
      flood = encode_flood_labels(reference.triangles, reference.vertex_count(), frame.labels,
                                  frame.seeds);
    if (flood) {
      fmt::ByteWriter by_flood;
      by_flood.put_varint(flood->size());
      by_flood.put_bytes(*flood);
      // The same rule as the neighbour coding's (kTrianglesPerSavedLabelByte).
      const size_t flood_saved = label_field.bytes().size() -
                                 std::min(label_field.bytes().size(), by_flood.bytes().size());
      if (flood_saved * kTrianglesPerSavedLabelByte >= reference.triangle_count() &&
          flood_saved > 0) {
        label_field = std::move(by_flood);
        context_labels = false;
        flooded = true;
      }
    }
  }
  w.put_u8(uint8_t((range ? kFlagRangeCodedResiduals : 0) |
                   (frame.weld_radius != 0 ? kFlagPositionWelds : 0) |
                   (frame.derived_fill ? kFlagDerivedFill : 0) |
                   (frame.strip_triangles != 0 ? kFlagCodedStrip : 0) |
                   (context_labels ? kFlagContextLabels : 0) | (flooded ? kFlagFloodLabels : 0) |
                   (frame.splits.empty() ? 0 : kFlagReuseSplits)));
  w.put_varint(frame.patches.size());
  for (const PatchMotion& p : frame.patches) {
    w.put_u8(uint8_t(p.mode));
    for (int32_t v : p.rotation) w.put_svarint(v);
    for (int32_t v : p.translation) w.put_svarint(v);
  }
  w.put_bytes(label_field.bytes());
  std::vector<int64_t> deltas(frame.residuals.size());
  for (uint32_t i = 0; i < layout.vertices.size(); ++i)
    for (int c = 0; c < count[i]; ++c)
      deltas[first[i] + uint32_t(c)] = int64_t(frame.residuals[first[i] + uint32_t(c)]) -
                                       predictor.predict(frame.residuals, i, c);
  if (range) {
    const std::vector<uint8_t> coded = encode_range_residuals(predictor, deltas);
    w.put_varint(coded.size());
    w.put_bytes(coded);
  } else {
    fmt::ByteWriter res;
    for (int64_t d : deltas) res.put_svarint(d);
    MC_RETURN_IF_ERROR(put_section(w, res.bytes()));
  }
  if (!frame.splits.empty()) {
    const std::vector<uint8_t> coded = encode_reuse_splits(frame.splits);
    if (frame.splits.size() > kSplitsPerByte * (coded.size() + 1))
      return invalid_argument("predicted frame: " + std::to_string(frame.splits.size()) +
                              " splits in " + std::to_string(coded.size()) + " bytes");
    w.put_varint(frame.splits.size());
    w.put_varint(coded.size());
    w.put_bytes(coded);
  }
  if (frame.weld_radius != 0) {
    w.put_varint(frame.weld_radius);
    w.put_varint(frame.weld_exceptions.size());
    uint64_t next = 0;  // the first point an exception may name
    for (const WeldException& e : frame.weld_exceptions) {
      w.put_varint(e.point - next);
      w.put_varint(e.value);
      next = uint64_t(e.point) + 1;
    }
  }
  if (frame.strip_triangles != 0) {
    w.put_varint(frame.strip_triangles);
    w.put_varint(frame.strip.size());
    w.put_bytes(frame.strip);
  }
  w.put_varint(frame.remainder.size());
  w.put_bytes(frame.remainder);
  return w.take();
}

StatusOr<ResidualSectionSpan> locate_residual_section(std::span<const uint8_t> payload) {
  fmt::ByteReader r(payload);
  MC_RETURN_IF_ERROR(r.read_u8().status());
  MC_ASSIGN_OR_RETURN(const uint64_t patches, r.read_varint());
  if (patches * 7 > r.remaining()) return corrupt_stream("predicted frame: patches past the end");
  for (uint64_t k = 0; k < patches; ++k) {
    MC_RETURN_IF_ERROR(r.read_u8().status());
    for (int v = 0; v < 6; ++v) MC_RETURN_IF_ERROR(r.read_svarint().status());
  }
  MC_ASSIGN_OR_RETURN(const uint64_t labels, r.read_varint());
  MC_RETURN_IF_ERROR(r.read_bytes(labels).status());
  ResidualSectionSpan s;
  s.start = payload.size() - r.remaining();
  MC_ASSIGN_OR_RETURN(const uint64_t size, r.read_varint());
  s.begin = payload.size() - r.remaining();
  MC_RETURN_IF_ERROR(r.read_bytes(size).status());
  s.end = s.begin + size_t(size);
  return s;
}

namespace {

// parse_predicted_frame(), leaving in `region` what the labels give of the reused region (the
// decoder's reconstruction reads it again).
StatusOr<PredictedFrame> parse_payload(std::span<const uint8_t> payload, const Mesh& reference,
                                       uint64_t max_elements, uint16_t format_minor,
                                       ReusedRegion& region) {
  PredictedFrame frame;
  fmt::ByteReader r(payload);
  MC_ASSIGN_OR_RETURN(const uint8_t flags, r.read_u8());
  MC_RETURN_IF_ERROR(check_payload_flags(flags, format_minor));
  frame.derived_fill = (flags & kFlagDerivedFill) != 0;
  MC_ASSIGN_OR_RETURN(const uint64_t patches, r.read_varint());
  const size_t triangles = reference.triangle_count();
  // Each patch takes at least 7 bytes and reuses at least one triangle.
  if (patches > triangles || patches * 7 > r.remaining())
    return corrupt_stream("predicted frame: " + std::to_string(patches) + " patches for " +
                          std::to_string(triangles) + " reference triangles");
  frame.patches.resize(size_t(patches));
  for (PatchMotion& p : frame.patches) {
    MC_ASSIGN_OR_RETURN(const uint8_t mode, r.read_u8());
    if (mode >= kResidualModeCount)
      return corrupt_stream("predicted frame: residual mode " + std::to_string(mode));
    p.mode = ResidualMode(mode);
    for (int32_t* v : {&p.rotation[0], &p.rotation[1], &p.rotation[2], &p.translation[0],
                       &p.translation[1], &p.translation[2]}) {
      MC_ASSIGN_OR_RETURN(const int64_t x, r.read_svarint());
      if (x < INT32_MIN || x > INT32_MAX)
        return corrupt_stream("predicted frame: motion value out of range");
      *v = int32_t(x);
    }
    const int64_t rx = p.rotation[0], ry = p.rotation[1], rz = p.rotation[2];
    if (rx * rx + ry * ry + rz * rz > (int64_t(1) << (2 * kRotationBits)))
      return corrupt_stream("predicted frame: rotation is not a unit quaternion");
  }
  if ((flags & kFlagContextLabels) != 0 && (flags & kFlagFloodLabels) != 0)
    return corrupt_stream("predicted frame: labels both by their neighbours and by a flood");
  if ((flags & (kFlagContextLabels | kFlagFloodLabels)) != 0) {
    MC_ASSIGN_OR_RETURN(const uint64_t size, r.read_varint());
    if (size > r.remaining())
      return corrupt_stream("predicted frame: labels section runs past the payload");
    MC_ASSIGN_OR_RETURN(auto coded, r.read_bytes(size));
    if ((flags & kFlagFloodLabels) != 0) {
      MC_ASSIGN_OR_RETURN(frame.labels,
                          decode_flood_labels(coded, reference.triangles, reference.vertex_count(),
                                              uint32_t(patches), frame.seeds));
    } else {
      MC_ASSIGN_OR_RETURN(frame.labels,
                          decode_context_labels(reference.triangles, uint32_t(patches), coded));
    }
  } else {
    // Labels: at most 2 varints of 10 bytes per triangle.
    MC_ASSIGN_OR_RETURN(auto label_bytes, read_section(r, 20 * uint64_t(triangles) + 20, "labels"));
    MC_RETURN_IF_ERROR(decode_labels(label_bytes, triangles, uint32_t(patches), frame.labels));
  }
  region = reused_region(reference, frame.labels);
  const ReuseLayout& layout = region.layout;
  std::vector<uint32_t> first;
  std::vector<uint8_t> count;
  uint64_t total = 0;
  residual_slots(layout, frame.patches, first, count, &total);
  if (total > 3 * max_elements) return limit_exceeded("predicted frame: too many residuals");
  const ResidualPredictor predictor{layout, region.edges, first, count};
  frame.residuals.resize(size_t(total));
  if ((flags & kFlagRangeCodedResiduals) != 0) {
    MC_ASSIGN_OR_RETURN(const uint64_t size, r.read_varint());
    if (size > r.remaining())
      return corrupt_stream("predicted frame: residuals section runs past the payload");
    MC_ASSIGN_OR_RETURN(auto coded, r.read_bytes(size));
    MC_RETURN_IF_ERROR(decode_range_residuals(coded, predictor, frame.residuals));
  } else {
    MC_RETURN_IF_ERROR(decode_zstd_residuals(r, total, predictor, frame.residuals));
  }
  if ((flags & kFlagReuseSplits) != 0) {
    MC_ASSIGN_OR_RETURN(const uint64_t split_count, r.read_varint());
    if (split_count == 0 || split_count > region.triangles.size())
      return corrupt_stream("predicted frame: " + std::to_string(split_count) + " splits of " +
                            std::to_string(region.triangles.size()) + " reused triangles");
    if (split_count > max_elements)
      return limit_exceeded("predicted frame: " + std::to_string(split_count) +
                            " splits, more than " + std::to_string(max_elements));
    MC_ASSIGN_OR_RETURN(const uint64_t size, r.read_varint());
    if (size > r.remaining())
      return corrupt_stream("predicted frame: splits of " + std::to_string(size) +
                            " bytes run past the payload");
    if (split_count > kSplitsPerByte * (size + 1))
      return corrupt_stream("predicted frame: " + std::to_string(split_count) + " splits in " +
                            std::to_string(size) + " bytes");
    MC_ASSIGN_OR_RETURN(auto coded, r.read_bytes(size));
    auto splits = decode_reuse_splits(coded, uint32_t(split_count));
    if (!splits.ok()) return splits.status().with_context("predicted frame");
    frame.splits = std::move(*splits);
  }
  if ((flags & kFlagPositionWelds) != 0) {
    MC_ASSIGN_OR_RETURN(const uint64_t radius, r.read_varint());
    if (radius == 0 || radius > kMaxWeldRadius)
      return corrupt_stream("predicted frame: weld radius " + std::to_string(radius) + " (1.." +
                            std::to_string(kMaxWeldRadius) + ")");
    frame.weld_radius = uint32_t(radius);
    // Exceptions: (gap, value) pairs of at least two bytes each.
    MC_ASSIGN_OR_RETURN(const uint64_t exceptions, r.read_varint());
    if (exceptions > r.remaining() / 2)
      return corrupt_stream("predicted frame: " + std::to_string(exceptions) +
                            " weld exceptions past the payload");
    frame.weld_exceptions.resize(size_t(exceptions));
    uint64_t next = 0;
    for (WeldException& e : frame.weld_exceptions) {
      MC_ASSIGN_OR_RETURN(const uint64_t gap, r.read_varint());
      MC_ASSIGN_OR_RETURN(const uint64_t value, r.read_varint());
      if (gap >= (uint64_t(1) << 32) - next || value > layout.vertices.size() + frame.splits.size())
        return corrupt_stream("predicted frame: weld exception (gap " + std::to_string(gap) +
                              ", value " + std::to_string(value) + ") out of range");
      e.point = uint32_t(next + gap);
      e.value = uint32_t(value);
      next = uint64_t(e.point) + 1;
    }
  }
  if ((flags & kFlagCodedStrip) != 0) {
    MC_ASSIGN_OR_RETURN(const uint64_t strip_count, r.read_varint());
    if (strip_count == 0) return corrupt_stream("predicted frame: a strip of no triangles");
    if (strip_count > max_elements || strip_count > UINT32_MAX)
      return limit_exceeded("predicted frame: " + std::to_string(strip_count) +
                            " strip triangles, more than " + std::to_string(max_elements));
    MC_ASSIGN_OR_RETURN(const uint64_t size, r.read_varint());
    if (size > r.remaining())
      return corrupt_stream("predicted frame: strip of " + std::to_string(size) +
                            " bytes runs past the payload");
    MC_ASSIGN_OR_RETURN(auto strip, r.read_bytes(size));
    frame.strip_triangles = uint32_t(strip_count);
    frame.strip.assign(strip.begin(), strip.end());
  }
  MC_ASSIGN_OR_RETURN(const uint64_t remainder_size, r.read_varint());
  if (remainder_size != r.remaining())
    return corrupt_stream("predicted frame: remainder of " + std::to_string(remainder_size) +
                          " bytes, " + std::to_string(r.remaining()) + " left");
  if (frame.weld_radius != 0 && remainder_size == 0)
    return corrupt_stream("predicted frame: position welds without a remainder");
  MC_ASSIGN_OR_RETURN(auto rem, r.read_bytes(remainder_size));
  frame.remainder.assign(rem.begin(), rem.end());
  return frame;
}

// The fill rule (format 1.4): the triangles that close the gaps between the reused region
// (`mesh`'s triangles so far, on its first `reused` vertices, with its edge index `edges` and
// boundary edges `boundary`) and the remainder's triangles `remainder` (output corners).
StatusOr<std::vector<Triangle>> decoded_fill(const Mesh& mesh, size_t reused,
                                             const ReusedEdges& edges,
                                             std::span<const uint64_t> boundary,
                                             std::span<const Triangle> remainder) {
  const FillRegion region{std::span<const Vec3f>(mesh.positions).first(reused), boundary,
                          edges.offsets, edges.earlier};
  SeamFill fill = fill_seam_gaps(region, edges_between_reused(remainder, uint32_t(reused)));
  if (!fill.status.ok()) return fill.status.with_context("predicted frame");
  return std::move(fill.triangles);
}

// The decoding process's remainder step: the Draco remainder decoded and its points welded (by
// the weld attribute, or by position to the ends of the reused region's `boundary` edges);
// the new points are appended to `new_positions` (the i-th appended is output vertex
// reused + i; the decoder appends to the reused region's own positions) and the triangles come
// back with output corners. `reused` is the reused region as decoded so far.
StatusOr<std::vector<Triangle>> resolve_remainder(const PredictedFrame& frame, const Mesh& reused,
                                                  std::span<const uint64_t> boundary, double step,
                                                  uint64_t max_elements,
                                                  std::vector<Vec3f>& new_positions) {
  std::vector<Triangle> remainder;
  if (frame.remainder.empty()) return remainder;
  if (frame.weld_radius > kMaxWeldRadius)
    return corrupt_stream("predicted frame: weld radius out of range");
  auto rem = decode_remainder(frame, max_elements);
  if (!rem.ok()) return rem.status().with_context("predicted frame remainder");
  const size_t nr = rem->mesh.vertex_count(), n_reused = reused.vertex_count();
  if (n_reused + nr > max_elements ||
      reused.triangle_count() + rem->mesh.triangle_count() > max_elements)
    return limit_exceeded("predicted frame: more than " + std::to_string(max_elements) +
                          " vertices or triangles");
  if (frame.weld_radius != 0) {
    auto weld = weld_to_candidates(reused, boundary_vertices(boundary), rem->mesh.positions,
                                   weld_radius(step, frame.weld_radius), frame.weld_exceptions);
    if (!weld.ok()) return weld.status().with_context("predicted frame remainder");
    rem->values = std::move(*weld);
  }
  std::vector<uint32_t> index(nr);
  const size_t first = new_positions.size();  // read after the weld search read `reused`
  new_positions.reserve(first + nr);
  for (size_t i = 0; i < nr; ++i) {
    const uint32_t weld = rem->values[i];
    if (weld > n_reused)
      return corrupt_stream("predicted frame: weld value " + std::to_string(weld) + " but " +
                            std::to_string(n_reused) + " reused vertices");
    if (weld > 0) {
      index[i] = weld - 1;
      continue;
    }
    index[i] = uint32_t(n_reused + new_positions.size() - first);
    new_positions.push_back(rem->mesh.positions[i]);
  }
  remainder.reserve(rem->mesh.triangle_count());
  for (const Triangle& t : rem->mesh.triangles)
    remainder.push_back({index[t[0]], index[t[1]], index[t[2]]});
  return remainder;
}

// reconstruct_predicted() with the reused region of the frame's labels.
StatusOr<DecodedFrame> reconstruct(const DecodedFrame& reference, const PredictedFrame& frame,
                                   int quantization_bits, uint64_t max_elements,
                                   ReusedRegion region) {
  const Mesh& ref = reference.mesh;
  if (reference.vertex_ids.size() != ref.vertex_count())
    return internal_error("reference frame without vertex ids");
  const ReuseLayout& layout = region.layout;
  const double step = residual_step(ref, quantization_bits);
  if (!layout.vertices.empty() && !(step > 0.0))
    return corrupt_stream("predicted frame: quantization bits " +
                          std::to_string(quantization_bits) + " give no residual step");
  // Normals only where a patch codes along them (vector and motion-only patches do not).
  const bool any_normal =
      std::any_of(frame.patches.begin(), frame.patches.end(),
                  [](const PatchMotion& p) { return p.mode == ResidualMode::kNormal; });
  const std::vector<Vec3d> normals = any_normal ? reference_normals(ref) : std::vector<Vec3d>();
  std::vector<RigidMotion> motions;
  motions.reserve(frame.patches.size());
  for (const PatchMotion& p : frame.patches) motions.push_back(dequantize_motion(p, step));

  DecodedFrame out;
  Mesh& mesh = out.mesh;
  const size_t reused = layout.vertices.size();
  mesh.positions.resize(reused);
  out.vertex_ids.resize(reused);
  out.source_vertex.resize(reused);
  out.next_id = reference.next_id;
  size_t at = 0;
  for (size_t i = 0; i < reused; ++i) {
    const uint32_t v = layout.vertices[i];
    const PatchMotion& pm = frame.patches[layout.owner[i]];
    const RigidMotion& m = motions[layout.owner[i]];
    Vec3d p = m.apply(to_d(ref.positions[v]));
    if (pm.mode == ResidualMode::kNormal) {
      if (at >= frame.residuals.size()) return corrupt_stream("predicted frame: residuals short");
      const Vec3d n = m.rotate(normals[v]);
      const double d = double(frame.residuals[at++]) * step;
      for (int a = 0; a < 3; ++a) p[size_t(a)] += d * n[size_t(a)];
    } else if (pm.mode == ResidualMode::kVector) {
      if (at + 3 > frame.residuals.size())
        return corrupt_stream("predicted frame: residuals short");
      for (int a = 0; a < 3; ++a) p[size_t(a)] += double(frame.residuals[at++]) * step;
    }
    for (int a = 0; a < 3; ++a) {
      const float c = float(p[size_t(a)]);
      if (!std::isfinite(c)) return corrupt_stream("predicted frame: vertex is not finite");
      mesh.positions[i][size_t(a)] = c;
    }
    out.vertex_ids[i] = reference.vertex_ids[v];
    out.source_vertex[i] = v;
  }
  if (at != frame.residuals.size()) return corrupt_stream("predicted frame: residuals left over");
  mesh.triangles = std::move(region.triangles);
  // The splits refine the reused region; the steps after them see it refined. Its boundary
  // edges stay, and so do its edges between boundary vertices (no split touches either), which
  // is all that the weld rule, the strip and the fill rule read of the edge index.
  if (!frame.splits.empty()) {
    out.first_split = uint32_t(reused);
    if (Status st = apply_reuse_splits(mesh, frame.splits, step, max_elements,
                                       region.edges.boundary, &out.split_corners);
        !st.ok())
      return st.with_context("predicted frame");
  }
  const size_t region_vertices = mesh.positions.size();
  const std::vector<uint64_t>& boundary = region.edges.boundary;
  MC_ASSIGN_OR_RETURN(std::vector<Triangle> remainder,
                      resolve_remainder(frame, mesh, boundary, step, max_elements, mesh.positions));
  const size_t fresh = mesh.positions.size() - reused;
  if (out.next_id + fresh > uint64_t(UINT32_MAX) + 1)
    return limit_exceeded("predicted frame: more than 2^32 vertex ids in one group");
  for (size_t i = 0; i < fresh; ++i) {
    out.vertex_ids.push_back(uint32_t(out.next_id++));
    out.source_vertex.push_back(DecodedFrame::kNoSource);
  }
  if (frame.strip_triangles != 0) {
    if (mesh.triangles.size() + remainder.size() + frame.strip_triangles > max_elements)
      return limit_exceeded("predicted frame: more than " + std::to_string(max_elements) +
                            " triangles with the strip");
    const StripRegion strip_region{uint32_t(mesh.positions.size()), boundary, remainder};
    auto strip = decode_strip(strip_region, frame.strip_triangles, frame.strip);
    if (!strip.ok()) return strip.status();
    remainder.insert(remainder.end(), strip->begin(), strip->end());
  }
  std::vector<Triangle> fill;
  if (frame.derived_fill) {
    MC_ASSIGN_OR_RETURN(fill,
                        decoded_fill(mesh, region_vertices, region.edges, boundary, remainder));
    if (mesh.triangles.size() + remainder.size() + fill.size() > max_elements)
      return limit_exceeded("predicted frame: more than " + std::to_string(max_elements) +
                            " triangles with the seam fill");
  }
  mesh.triangles.reserve(mesh.triangles.size() + remainder.size() + fill.size());
  mesh.triangles.insert(mesh.triangles.end(), remainder.begin(), remainder.end());
  mesh.triangles.insert(mesh.triangles.end(), fill.begin(), fill.end());
  return out;
}

}  // namespace

StatusOr<OutputRemainder> output_remainder(const PredictedFrame& coded, const Mesh& reused,
                                           double step, uint64_t max_elements) {
  OutputRemainder out;
  const ReusedEdges edges = reused_edges(reused.triangles, reused.vertex_count());
  MC_ASSIGN_OR_RETURN(out.triangles, resolve_remainder(coded, reused, edges.boundary, step,
                                                       max_elements, out.new_positions));
  out.reused_boundary = edges.boundary;
  return out;
}

StatusOr<PredictedFrame> parse_predicted_frame(std::span<const uint8_t> payload,
                                               const Mesh& reference, uint64_t max_elements,
                                               uint16_t format_minor) {
  ReusedRegion region;
  return parse_payload(payload, reference, max_elements, format_minor, region);
}

StatusOr<DecodedFrame> reconstruct_predicted(const DecodedFrame& reference,
                                             const PredictedFrame& frame, int quantization_bits,
                                             uint64_t max_elements) {
  if (frame.labels.size() != reference.mesh.triangle_count())
    return corrupt_stream("predicted frame: labels do not match the reference");
  return reconstruct(reference, frame, quantization_bits, max_elements,
                     reused_region(reference.mesh, frame.labels));
}

ResidualPrediction::ResidualPrediction(const Mesh& reference, std::span<const uint32_t> labels,
                                       std::span<const PatchMotion> patches)
    : layout_(reuse_layout(reference, labels)) {
  uint64_t total = 0;
  residual_slots(layout_, patches, first_, count_, &total);
  ReusedEdges edges =
      reused_edges(reused_triangles(reference, labels, layout_), layout_.vertices.size());
  offsets_ = std::move(edges.offsets);
  items_ = std::move(edges.earlier);
}

int64_t ResidualPrediction::predict(std::span<const int32_t> residuals, uint32_t i, int c) const {
  return neighbour_mean(offsets_, items_, layout_.owner, first_, count_, residuals, i, c);
}

StatusOr<DecodedFrame> decode_predicted_frame(std::span<const uint8_t> payload,
                                              const DecodedFrame& reference, int quantization_bits,
                                              uint64_t max_elements, uint16_t format_minor) {
  ReusedRegion region;
  MC_ASSIGN_OR_RETURN(PredictedFrame frame,
                      parse_payload(payload, reference.mesh, max_elements, format_minor, region));
  return reconstruct(reference, frame, quantization_bits, max_elements, std::move(region));
}

}  // namespace mc
