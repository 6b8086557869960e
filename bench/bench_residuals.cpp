// bench_residuals: the predicted-frame residual codings side by side on the same frames. For
// each predicted frame of the given .mcs streams it parses the payload (either coding), writes
// the same PredictedFrame again with format 1.1's zstd varints and with format 1.2's range
// coding (codec/residual_coder.h), and prints the order-0 entropy of the deltas (H0, bytes),
// the residual section (with its size varint) and the payload in bytes, and the CPU time to
// parse and to decode each payload (best of --runs). Because both codings serialize one
// PredictedFrame, the comparison does not depend on the encoder that planned it. The last five
// columns are the labels: the bytes of their field as format 1.1's zstd runs and as format 1.6's
// neighbour coding (codec/label_coder.h), the time to decode the latter (best of --runs), and
// for a frame coded with seeds (format 1.7) the bytes of the seeds' flood field and the time to
// decode it (codec/region_flood.h; 0 for other frames).
//
// Usage: bench_residuals [--runs N] STREAM.mcs...
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <map>
#include <string>
#include <vector>

#include "codec/decoder.h"
#include "codec/label_coder.h"
#include "codec/predicted_frame.h"
#include "codec/region_flood.h"
#include "format/bytes.h"
#include "format/compression.h"

namespace {

using namespace mc;

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + double(ts.tv_nsec) * 1e-9;
}

// Best of `runs` CPU timings of `f` (the machine is shared: wall time measures neighbours).
template <typename F>
double best_of(int runs, F&& f) {
  double best = 1e300;
  for (int r = 0; r < runs; ++r) {
    const double c = thread_cpu_seconds();
    f();
    best = std::min(best, thread_cpu_seconds() - c);
  }
  return best;
}

// A payload's residual section: its bytes, and its size with the size varint.
std::span<const uint8_t> residual_section(std::span<const uint8_t> payload, size_t* bytes) {
  const ResidualSectionSpan at = *locate_residual_section(payload);
  *bytes = at.end - at.start;
  return payload.subspan(at.begin, at.end - at.begin);
}

// Order-0 entropy, in bytes, of the deltas a 1.1 payload codes (its zstd section holds them
// as ZigZag varints).
double delta_entropy_bytes(std::span<const uint8_t> zstd_payload, size_t count) {
  size_t unused = 0;
  const auto section = residual_section(zstd_payload, &unused);
  if (section.empty()) return 0;
  const std::vector<uint8_t> raw = *fmt::zstd_decompress(section, 10 * count + 10);
  fmt::ByteReader r(raw);
  std::map<int64_t, size_t> counts;
  for (size_t i = 0; i < count; ++i) ++counts[*r.read_svarint()];
  double bits = 0;
  for (const auto& [v, c] : counts) bits -= double(c) * std::log2(double(c) / double(count));
  return bits / 8;
}

// The bytes of a payload before its Labels field: Flags, the patch count and the patches.
size_t bytes_before_labels(const PredictedFrame& f) {
  fmt::ByteWriter w;
  w.put_u8(0);
  w.put_varint(f.patches.size());
  for (const PatchMotion& p : f.patches) {
    w.put_u8(uint8_t(p.mode));
    for (int32_t v : p.rotation) w.put_svarint(v);
    for (int32_t v : p.translation) w.put_svarint(v);
  }
  return w.size();
}

struct Totals {
  size_t label_runs = 0, label_neighbours = 0, label_flood = 0, flooded = 0;
  double label_decode = 0, flood_decode = 0;
  size_t frames = 0, residuals = 0;
  size_t zstd_section = 0, range_section = 0, zstd_payload = 0, range_payload = 0;
  double entropy = 0;
  double parse_zstd = 0, parse_range = 0, decode_zstd = 0, decode_range = 0;
};

}  // namespace

int main(int argc, char** argv) {
  int runs = 20;
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--runs") == 0 && i + 1 < argc)
      runs = std::max(1, std::atoi(argv[++i]));
    else
      files.push_back(argv[i]);
  }
  if (files.empty()) {
    std::fprintf(stderr, "usage: bench_residuals [--runs N] STREAM.mcs...\n");
    return 1;
  }
  for (const std::string& file : files) {
    auto decoder = Decoder::open_file(file);
    if (!decoder.ok()) {
      std::fprintf(stderr, "%s\n", decoder.status().to_string().c_str());
      return 3;
    }
    const int qp = decoder->header().quantization_bits;
    std::printf("%s\n%5s %6s %7s %9s %9s %8s %9s %9s %8s %8s %8s %8s %8s %8s %8s %8s %8s\n",
                file.c_str(), "frame", "resid", "H0", "zstd sec", "range sec", "saving", "zstd pay",
                "range pay", "parse z", "parse r", "decode z", "decode r", "lab runs", "lab nbr",
                "lab dec", "lab fld", "fld dec");
    Totals t;
    for (uint32_t i = 1; i < decoder->frame_count(); ++i) {
      if (decoder->frames()[i].type != fmt::FrameType::kPredicted) continue;
      auto ref = decoder->decode_frame_state(i - 1);
      auto payload = decoder->frame_payload(i);
      if (!ref.ok() || !payload.ok()) return 3;
      auto frame = parse_predicted_frame(*payload, ref->mesh, uint64_t(1) << 28);
      if (!frame.ok()) {
        std::fprintf(stderr, "frame %u: %s\n", i, frame.status().to_string().c_str());
        return 3;
      }
      const auto zstd =
          *serialize_predicted_frame(*frame, ref->mesh, ResidualCoding::kZstdVarints);
      const auto range = *serialize_predicted_frame(*frame, ref->mesh, ResidualCoding::kRange);
      // Both must decode (in a stream of this decoder's minor: the payloads keep the frame's
      // other flags), or the timings below measure an early error.
      for (const std::vector<uint8_t>* p : {&zstd, &range})
        if (auto d = decode_predicted_frame(*p, *ref, qp, uint64_t(1) << 28); !d.ok()) {
          std::fprintf(stderr, "frame %u: %s\n", i, d.status().to_string().c_str());
          return 3;
        }
      const double pz =
          best_of(runs, [&] { (void)parse_predicted_frame(zstd, ref->mesh, uint64_t(1) << 28); });
      const double pr =
          best_of(runs, [&] { (void)parse_predicted_frame(range, ref->mesh, uint64_t(1) << 28); });
      const double dz =
          best_of(runs, [&] { (void)decode_predicted_frame(zstd, *ref, qp, uint64_t(1) << 28); });
      const double dr =
          best_of(runs, [&] { (void)decode_predicted_frame(range, *ref, qp, uint64_t(1) << 28); });
      size_t sz = 0, sr = 0;
      (void)residual_section(zstd, &sz);
      (void)residual_section(range, &sr);
      const double h0 = delta_entropy_bytes(zstd, frame->residuals.size());
      // The labels: the runs' field from the zstd payload (which always writes runs), the
      // neighbour coding's field as its size varint and bytes.
      const size_t lr = locate_residual_section(zstd)->start - bytes_before_labels(*frame);
      const uint32_t patches = uint32_t(frame->patches.size());
      const std::vector<uint8_t> coded =
          encode_context_labels(ref->mesh.triangles, frame->labels, patches);
      fmt::ByteWriter size_varint;
      size_varint.put_varint(coded.size());
      const size_t ln = size_varint.size() + coded.size();
      const double ld =
          best_of(runs, [&] { (void)decode_context_labels(ref->mesh.triangles, patches, coded); });
      size_t lf = 0;
      double fd = 0;
      if (!frame->seeds.empty()) {
        const std::vector<uint8_t> field = *encode_flood_labels(
            ref->mesh.triangles, ref->mesh.vertex_count(), frame->labels, frame->seeds);
        fmt::ByteWriter field_size;
        field_size.put_varint(field.size());
        lf = field_size.size() + field.size();
        std::vector<RegionSeed> seeds;
        fd = best_of(runs, [&] {
          (void)decode_flood_labels(field, ref->mesh.triangles, ref->mesh.vertex_count(), patches,
                                    seeds);
        });
        ++t.flooded;
      }
      std::printf(
          "%5u %6zu %7.0f %9zu %9zu %7.1f%% %9zu %9zu %7.3fms %7.3fms %7.3fms %7.3fms "
          "%8zu %8zu %6.3fms %8zu %6.3fms\n",
          i, frame->residuals.size(), h0, sz, sr, 100.0 * (1.0 - double(sr) / double(sz)),
          zstd.size(), range.size(), pz * 1e3, pr * 1e3, dz * 1e3, dr * 1e3, lr, ln, ld * 1e3, lf,
          fd * 1e3);
      t.label_runs += lr;
      t.label_neighbours += ln;
      t.label_decode += ld;
      t.label_flood += lf;
      t.flood_decode += fd;
      ++t.frames;
      t.residuals += frame->residuals.size();
      t.entropy += h0;
      t.zstd_section += sz;
      t.range_section += sr;
      t.zstd_payload += zstd.size();
      t.range_payload += range.size();
      t.parse_zstd += pz;
      t.parse_range += pr;
      t.decode_zstd += dz;
      t.decode_range += dr;
    }
    if (t.frames == 0) continue;
    const double n = double(t.frames);
    std::printf(
        "%5s %6.0f %7.1f %9.1f %9.1f %7.1f%% %9.1f %9.1f %7.3fms %7.3fms %7.3fms "
        "%7.3fms %8.1f %8.1f %6.3fms %8.1f %6.3fms\n",
        "mean", double(t.residuals) / n, t.entropy / n, double(t.zstd_section) / n,
        double(t.range_section) / n,
        100.0 * (1.0 - double(t.range_section) / double(t.zstd_section)),
        double(t.zstd_payload) / n, double(t.range_payload) / n, t.parse_zstd / n * 1e3,
        t.parse_range / n * 1e3, t.decode_zstd / n * 1e3, t.decode_range / n * 1e3,
        double(t.label_runs) / n, double(t.label_neighbours) / n, t.label_decode / n * 1e3,
        double(t.label_flood) / n, t.flood_decode / n * 1e3);
    std::printf(
        "labels over %zu predicted frames: %zu bytes as runs, %zu coded by their "
        "neighbours; %zu frames with seeds, %zu bytes as their flood\n",
        t.frames, t.label_runs, t.label_neighbours, t.flooded, t.label_flood);
  }
  return 0;
}
