#include "codec/region_flood.h"

#include <algorithm>
#include <memory>
#include <string>

#include "codec/label_coder.h"
#include "format/bytes.h"

namespace mc {

std::vector<uint32_t> flood_labels(std::span<const Triangle> triangles, size_t vertices,
                                   std::span<const uint32_t> reused,
                                   std::span<const RegionSeed> seeds, size_t* unreached) {
  const size_t n = std::min(triangles.size(), reused.size());
  std::vector<uint32_t> labels(triangles.size(), 0);
  // The reused triangles at each vertex, ascending (corners at or past `vertices` left out).
  const VertexTriangles at = vertex_triangles(triangles.first(n), vertices, reused);
  const size_t count = size_t(std::count_if(reused.begin(), reused.begin() + ptrdiff_t(n),
                                            [](uint32_t r) { return r != 0; }));
  // Breadth first over triangles; a corner spreads the label of the first triangle taken
  // from the queue that has it, once, so each entry of `at` is read once.
  std::vector<uint8_t> spread(vertices, 0);
  const std::unique_ptr<uint32_t[]> queue(new uint32_t[count + 1]);
  size_t tail = 0;
  uint32_t* label = labels.data();
  for (const RegionSeed& s : seeds) {
    if (s.label == 0 || s.triangle >= n || !reused[s.triangle] || label[s.triangle] != 0) continue;
    label[s.triangle] = s.label;
    queue[tail++] = s.triangle;
  }
  for (size_t head = 0; head < tail; ++head) {
    const uint32_t f = queue[head], l = label[f];
    for (uint32_t v : triangles[f]) {
      if (v >= vertices || spread[v]) continue;
      spread[v] = 1;
      // Branch-free: whether a triangle is new there is a coin toss.
      const std::span<const uint32_t> around = at.at(v);
      for (const uint32_t* g = around.data(); g != around.data() + around.size(); ++g) {
        const uint32_t old = label[*g];
        const uint32_t fresh = old == 0;
        label[*g] = old | (l & (0u - fresh));
        queue[tail] = *g;
        tail += fresh;
      }
    }
  }
  if (unreached) *unreached = count - tail;
  return labels;
}

std::optional<std::vector<uint8_t>> encode_flood_labels(std::span<const Triangle> triangles,
                                                        size_t vertices,
                                                        std::span<const uint32_t> labels,
                                                        std::span<const RegionSeed> seeds) {
  std::vector<uint32_t> mask(labels.size());
  for (size_t f = 0; f < labels.size(); ++f) mask[f] = labels[f] != 0;
  for (size_t i = 0; i < seeds.size(); ++i)
    if (seeds[i].triangle >= labels.size() || seeds[i].label == 0 ||
        (i > 0 && seeds[i].triangle <= seeds[i - 1].triangle))
      return std::nullopt;
  if (!std::ranges::equal(flood_labels(triangles, vertices, labels, seeds), labels))
    return std::nullopt;
  fmt::ByteWriter w;
  w.put_varint(seeds.size());
  int64_t last_label = 0;
  for (size_t i = 0; i < seeds.size(); ++i) {
    w.put_varint(i == 0 ? seeds[i].triangle : seeds[i].triangle - seeds[i - 1].triangle - 1);
    w.put_svarint(int64_t(seeds[i].label) - (last_label + 1));
    last_label = seeds[i].label;
  }
  w.put_bytes(encode_context_labels(triangles, mask, 1));
  return w.take();
}

StatusOr<std::vector<uint32_t>> decode_flood_labels(std::span<const uint8_t> bytes,
                                                    std::span<const Triangle> triangles,
                                                    size_t vertices, uint32_t patches,
                                                    std::vector<RegionSeed>& seeds) {
  fmt::ByteReader r(bytes);
  MC_ASSIGN_OR_RETURN(const uint64_t count, r.read_varint());
  // A seed takes two bytes at least, and names a distinct triangle.
  if (count > triangles.size() || count > r.remaining() / 2)
    return corrupt_stream("predicted frame: " + std::to_string(count) + " flood seeds in " +
                          std::to_string(bytes.size()) + " bytes for " +
                          std::to_string(triangles.size()) + " reference triangles");
  seeds.resize(size_t(count));
  uint64_t at = 0;
  int64_t last_label = 0;
  for (size_t i = 0; i < seeds.size(); ++i) {
    MC_ASSIGN_OR_RETURN(const uint64_t gap, r.read_varint());
    MC_ASSIGN_OR_RETURN(const int64_t d, r.read_svarint());
    if (gap >= triangles.size() || (at = i == 0 ? gap : at + gap + 1) >= triangles.size())
      return corrupt_stream("predicted frame: a flood seed past the reference's triangles");
    // |d| beyond the patch count is corrupt before the sum can overflow.
    if (d > int64_t(patches) || d < -int64_t(patches) || last_label + 1 + d < 1 ||
        last_label + 1 + d > int64_t(patches))
      return corrupt_stream("predicted frame: a flood seed's label outside 1.." +
                            std::to_string(patches));
    last_label += 1 + d;
    seeds[i] = {uint32_t(at), uint32_t(last_label)};
  }
  MC_ASSIGN_OR_RETURN(auto rest, r.read_bytes(r.remaining()));
  MC_ASSIGN_OR_RETURN(const std::vector<uint32_t> mask, decode_context_labels(triangles, 1, rest));
  for (const RegionSeed& s : seeds)
    if (!mask[s.triangle])
      return corrupt_stream("predicted frame: a flood seed on a triangle that is not reused");
  size_t unreached = 0;
  std::vector<uint32_t> labels = flood_labels(triangles, vertices, mask, seeds, &unreached);
  if (unreached != 0)
    return corrupt_stream("predicted frame: " + std::to_string(unreached) +
                          " reused triangles that no flood seed reaches");
  return labels;
}

}  // namespace mc
