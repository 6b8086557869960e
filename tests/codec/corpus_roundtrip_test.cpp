// Round trips of the real sequences in ../shared/corpus/real (written by other people's tools)
// through mcenc's path: read, encode, decode. Counts are kept (both sequences are manifold,
// where Draco keeps them) and every vertex is within the quantization bound.
#include <gtest/gtest.h>

#include <filesystem>

#include "codec/decoder.h"
#include "codec/encoder.h"
#include "codec/frame_source.h"
#include "codec/mesh_io.h"
#include "format/byte_io.h"
#include "tests/codec/codec_test_util.h"

namespace mc {
namespace {

namespace fs = std::filesystem;

struct RoundTrip {
  uint64_t stream_bytes = 0, draco_bytes = 0;
  uint32_t frames = 0;
};

void round_trip(const std::string& folder, size_t max_frames, RoundTrip* out) {
  const fs::path dir = fs::path(MC_SHARED_DIR) / "corpus" / "real" / folder;
  if (!fs::exists(dir)) GTEST_SKIP() << dir << " is not there";
  auto files = expand_frame_inputs({dir.string()});
  ASSERT_TRUE(files.ok()) << files.status().to_string();
  if (files->size() > max_frames) files->resize(max_frames);

  fmt::MemorySink sink;
  auto encoder = Encoder::create(&sink, {});
  ASSERT_TRUE(encoder.ok());
  std::vector<Mesh> originals;
  for (const std::string& f : *files) {
    auto mesh = read_mesh(f);
    ASSERT_TRUE(mesh.ok()) << mesh.status().to_string();
    FrameStats stats;
    ASSERT_TRUE(encoder->add_frame(*mesh, &stats).ok());
    out->draco_bytes += stats.draco_bytes;
    originals.push_back(std::move(*mesh));
  }
  ASSERT_TRUE(encoder->finish().ok());
  out->stream_bytes = sink.size();
  out->frames = uint32_t(originals.size());

  auto decoder = Decoder::open(std::make_unique<fmt::MemorySource>(sink.take()));
  ASSERT_TRUE(decoder.ok()) << decoder.status().to_string();
  ASSERT_EQ(decoder->frame_count(), originals.size());
  for (uint32_t i = 0; i < originals.size(); ++i) {
    auto mesh = decoder->decode_frame(i);
    ASSERT_TRUE(mesh.ok()) << mesh.status().to_string();
    EXPECT_EQ(mesh->vertex_count(), originals[i].vertex_count()) << "frame " << i;
    EXPECT_EQ(mesh->triangle_count(), originals[i].triangle_count()) << "frame " << i;
    const double bound = test::quantization_bound(originals[i], 11);
    EXPECT_TRUE(test::every_vertex_near(*mesh, originals[i], bound)) << "frame " << i;
    EXPECT_TRUE(test::every_vertex_near(originals[i], *mesh, bound)) << "frame " << i;
  }
}

TEST(CorpusRoundTrip, TvmcCollisionAllFramesAndContainerOverheadUnderOnePercent) {
  RoundTrip r;
  round_trip("tvmc-collision", 1000, &r);
  if (r.frames == 0) return;
  EXPECT_EQ(r.frames, 60u);
  EXPECT_LE(double(r.stream_bytes), 1.01 * double(r.draco_bytes))
      << "stream " << r.stream_bytes << " bytes, per-frame Draco " << r.draco_bytes;
}

TEST(CorpusRoundTrip, HorseGallop) {
  RoundTrip r;
  round_trip("horse-gallop", 8, &r);
  if (r.frames == 0) return;
  EXPECT_EQ(r.frames, 8u);
  EXPECT_LE(double(r.stream_bytes), 1.01 * double(r.draco_bytes));
}

}  // namespace
}  // namespace mc
