// Tests of the glTF/GLB reader and the GLB writers (codec/gltf_io.cpp, codec/glb_writer.cpp):
// round trips with custom attributes, a copied Draco payload decoded back through read_mesh,
// node transforms, strips and fans, external buffers, debug scenes, and malformed input.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstring>
#include <fstream>

#include "codec/mesh_io.h"
#include "draco/compression/encode.h"
#include "draco/mesh/triangle_soup_mesh_builder.h"
#include "format/file_io.h"
#include "tests/codec/mesh_io_test_util.h"

namespace mc {
namespace {

using nlohmann::json;

uint32_t le32(const std::vector<uint8_t>& b, size_t at) {
  return uint32_t(b[at]) | uint32_t(b[at + 1]) << 8 | uint32_t(b[at + 2]) << 16 |
         uint32_t(b[at + 3]) << 24;
}

// The JSON chunk and BIN chunk of a GLB, parsed here independently of the reader under test.
struct Glb {
  json doc;
  std::vector<uint8_t> bin;
};

Glb load_glb(const std::string& path) {
  Glb glb;
  StatusOr<std::vector<uint8_t>> bytes = fmt::read_file(path);
  EXPECT_TRUE(bytes.ok());
  if (!bytes.ok() || bytes->size() < 20) return glb;
  const std::vector<uint8_t>& b = *bytes;
  EXPECT_EQ(le32(b, 0), 0x46546C67u);  // "glTF"
  EXPECT_EQ(le32(b, 4), 2u);
  EXPECT_EQ(le32(b, 8), b.size());
  const uint32_t json_len = le32(b, 12);
  EXPECT_EQ(json_len % 4, 0u);
  glb.doc = json::parse(b.begin() + 20, b.begin() + 20 + json_len);
  const size_t bin_at = 20 + json_len;
  if (bin_at + 8 <= b.size()) {
    EXPECT_EQ(le32(b, bin_at + 4), 0x004E4942u);  // "BIN\0"
    glb.bin.assign(b.begin() + long(bin_at) + 8, b.begin() + long(bin_at + 8 + le32(b, bin_at)));
  }
  return glb;
}

TEST(GlbWriter, RoundTripsThroughReadMesh) {
  test::TempDir dir;
  for (const Mesh& m : {test::square_pyramid(), test::awkward_values(), Mesh{}}) {
    const std::string path = dir.file("m.glb");
    ASSERT_TRUE(write_glb(path, m).ok());
    StatusOr<Mesh> back = read_mesh(path);
    ASSERT_TRUE(back.ok()) << back.status().to_string();
    EXPECT_TRUE(test::same_mesh(m, *back));
  }
}

TEST(GlbWriter, WritesIdsAsFloatAndVelocitiesAndReadsThemBack) {
  test::TempDir dir;
  const Mesh m = test::square_pyramid();
  VertexExtras extras;
  extras.ids = {4, 3, 2, 1, 16777215};
  extras.velocities = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}, {-2, 0.5f, 0}};
  const std::string path = dir.file("x.glb");
  ASSERT_TRUE(write_glb(path, m, &extras).ok());
  const json doc = load_glb(path).doc;
  ASSERT_EQ(doc["meshes"].size(), 1u);
  const json& attributes = doc["meshes"][0]["primitives"][0]["attributes"];
  ASSERT_TRUE(attributes.contains("_ID"));
  // glTF 2.0 §3.7.2.1: application-specific attributes must not be UNSIGNED_INT.
  EXPECT_EQ(doc["accessors"][attributes["_ID"].get<int>()]["componentType"], 5126);
  EXPECT_EQ(doc["accessors"][attributes["_VELOCITY"].get<int>()]["type"], "VEC3");
  const json& pos = doc["accessors"][attributes["POSITION"].get<int>()];
  EXPECT_EQ(pos["min"].get<std::vector<double>>(), (std::vector<double>{0, 0, 0}));
  EXPECT_EQ(pos["max"].get<std::vector<double>>(), (std::vector<double>{1, 1, double(0.7071f)}));

  StatusOr<std::vector<uint8_t>> bytes = fmt::read_file(path);
  ASSERT_TRUE(bytes.ok());
  VertexExtras back;
  StatusOr<Mesh> read = read_gltf_bytes(*bytes, path, true, nullptr, &back);
  ASSERT_TRUE(read.ok()) << read.status().to_string();
  EXPECT_TRUE(test::same_mesh(m, *read));
  EXPECT_EQ(back.ids, extras.ids);
  EXPECT_EQ(back.velocities, extras.velocities);
}

TEST(GlbWriter, RejectsIdsThatAFloatCannotHoldExactly) {
  test::TempDir dir;
  VertexExtras extras;
  extras.ids = {0, 1, 2, 3, 16777216};
  EXPECT_EQ(write_glb(dir.file("x.glb"), test::square_pyramid(), &extras).code(),
            StatusCode::kInvalidArgument);
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

// Encodes `mesh` with Draco (positions only, lossless) and returns the payload and the
// position attribute's unique id.
std::vector<uint8_t> draco_encode(const Mesh& mesh, int* position_id) {
  draco::TriangleSoupMeshBuilder builder;
  builder.Start(int(mesh.triangles.size()));
  const int att = builder.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32);
  for (size_t f = 0; f < mesh.triangles.size(); ++f) {
    const Triangle& t = mesh.triangles[f];
    builder.SetAttributeValuesForFace(att, draco::FaceIndex(uint32_t(f)),
                                      mesh.positions[t[0]].data(), mesh.positions[t[1]].data(),
                                      mesh.positions[t[2]].data());
  }
  std::unique_ptr<draco::Mesh> dm = builder.Finalize();
  EXPECT_TRUE(dm);
  *position_id = int(dm->attribute(att)->unique_id());
  draco::Encoder encoder;
  draco::EncoderBuffer buffer;
  EXPECT_TRUE(encoder.EncodeMeshToBuffer(*dm, &buffer).ok());
  return std::vector<uint8_t>(buffer.data(), buffer.data() + buffer.size());
}

// Each triangle as its three corner positions, rotated to start at the smallest, sorted:
// equal for meshes that differ only in vertex numbering and triangle order.
std::vector<std::array<Vec3f, 3>> canonical_triangles(const Mesh& m) {
  std::vector<std::array<Vec3f, 3>> out;
  for (const Triangle& t : m.triangles) {
    std::array<Vec3f, 3> c = {m.positions[t[0]], m.positions[t[1]], m.positions[t[2]]};
    std::rotate(c.begin(), std::min_element(c.begin(), c.end()), c.end());
    out.push_back(c);
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(GlbDracoWriter, CopiedPayloadDecodesThroughReadMesh) {
  test::TempDir dir;
  const Mesh m = test::square_pyramid();
  int position_id = -1;
  const std::vector<uint8_t> payload = draco_encode(m, &position_id);
  const std::string path = dir.file("d.glb");
  ASSERT_TRUE(write_glb_draco(path, payload, uint32_t(m.vertex_count()),
                              uint32_t(m.triangle_count()), bounding_box(m), position_id)
                  .ok());
  const Glb glb = load_glb(path);
  EXPECT_EQ(glb.doc["extensionsRequired"], json::array({"KHR_draco_mesh_compression"}));
  const json& pos = glb.doc["accessors"][0];
  EXPECT_EQ(pos["count"], 5);
  EXPECT_FALSE(pos.contains("bufferView"));
  EXPECT_EQ(pos["max"][2].get<double>(), double(0.7071f));
  ASSERT_EQ(glb.doc["bufferViews"].size(), 1u);
  ASSERT_GE(glb.bin.size(), payload.size());
  EXPECT_TRUE(std::equal(payload.begin(), payload.end(), glb.bin.begin()));  // copied

  StatusOr<Mesh> back = read_mesh(path);
  ASSERT_TRUE(back.ok()) << back.status().to_string();
  EXPECT_EQ(back->vertex_count(), 5u);
  EXPECT_EQ(canonical_triangles(*back), canonical_triangles(m));
}

TEST(GlbDracoWriter, WrongAttributeIdOrCorruptPayloadIsBadInput) {
  test::TempDir dir;
  const Mesh m = test::square_pyramid();
  int position_id = -1;
  std::vector<uint8_t> payload = draco_encode(m, &position_id);
  const std::string path = dir.file("d.glb");
  ASSERT_TRUE(write_glb_draco(path, payload, 5, 4, bounding_box(m), position_id + 7).ok());
  EXPECT_EQ(read_mesh(path).status().code(), StatusCode::kBadInput);
  for (size_t i = 8; i < payload.size(); ++i) payload[i] = uint8_t(payload[i] ^ 0x5A);
  ASSERT_TRUE(write_glb_draco(path, payload, 5, 4, bounding_box(m), position_id).ok());
  StatusOr<Mesh> r = read_mesh(path);
  if (!r.ok()) {
    EXPECT_EQ(r.status().code(), StatusCode::kBadInput);
  }
  EXPECT_EQ(write_glb_draco(path, payload, 0, 4, bounding_box(m)).code(),
            StatusCode::kInvalidArgument);
}

// A .gltf with an external buffer: a quad as a TRIANGLE_STRIP under nested translate/scale
// nodes, and the same quad as a TRIANGLE_FAN under a mirroring matrix.
void write_transform_scene(const test::TempDir& dir) {
  std::vector<uint8_t> bin;
  const float quad[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
  const uint16_t strip[4] = {0, 1, 2, 3}, fan[4] = {0, 1, 3, 2};
  bin.resize(64);
  std::memcpy(bin.data(), quad, 48);
  std::memcpy(bin.data() + 48, strip, 8);
  std::memcpy(bin.data() + 56, fan, 8);
  std::ofstream(dir.file("scene.bin"), std::ios::binary)
      .write(reinterpret_cast<const char*>(bin.data()), std::streamsize(bin.size()));
  std::ofstream(dir.file("scene.gltf")) << R"({
    "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0, 2]}],
    "nodes": [{"translation": [10, 0, 0], "children": [1]},
              {"scale": [2, 2, 2], "mesh": 0},
              {"matrix": [-1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,5,1], "mesh": 1}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "mode": 5}]},
               {"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 0}, "indices": 2,
                                "mode": 6},
                               {"attributes": {"POSITION": 0}, "mode": 1}]}],
    "buffers": [{"uri": "scene.bin", "byteLength": 64}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48},
                    {"buffer": 0, "byteOffset": 48, "byteLength": 16}],
    "accessors": [
      {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
       "min": [0, 0, 0], "max": [1, 1, 0]},
      {"bufferView": 1, "byteOffset": 0, "componentType": 5123, "count": 4, "type": "SCALAR"},
      {"bufferView": 1, "byteOffset": 8, "componentType": 5123, "count": 4, "type": "SCALAR"}]
  })";
}

TEST(GltfReader, AppliesNodeTransformsAndTriangulatesStripsAndFans) {
  test::TempDir dir;
  write_transform_scene(dir);
  ReadReport report;
  StatusOr<Mesh> m = read_mesh(dir.file("scene.gltf"), &report);
  ASSERT_TRUE(m.ok()) << m.status().to_string();
  ASSERT_EQ(m->vertex_count(), 8u);
  EXPECT_EQ(m->positions[3], (Vec3f{12, 2, 0}));   // scaled by 2, moved by 10
  EXPECT_EQ(m->positions[5], (Vec3f{-1, 0, 5}));   // mirrored, moved by 5 in z
  ASSERT_EQ(m->triangle_count(), 4u);
  EXPECT_EQ(m->triangles[0], (Triangle{0, 1, 2}));  // strip: {v0 v1 v2}, {v1 v3 v2}
  EXPECT_EQ(m->triangles[1], (Triangle{1, 3, 2}));
  // Fan {v1 v3 v0}, {v3 v2 v0}, winding flipped back under the mirror, offset by 4.
  EXPECT_EQ(m->triangles[2], (Triangle{5, 4, 7}));
  EXPECT_EQ(m->triangles[3], (Triangle{7, 4, 6}));
  EXPECT_EQ(report.dropped_normals, 4u);
  EXPECT_EQ(report.skipped_lines, 1u);  // the LINES primitive
}

TEST(GltfReader, MeshesWithoutNodesAreReadUntransformed) {
  test::TempDir dir;
  write_transform_scene(dir);
  StatusOr<std::vector<uint8_t>> good = fmt::read_file(dir.file("scene.gltf"));
  ASSERT_TRUE(good.ok());
  std::string text(good->begin(), good->end());
  const size_t from = text.find(R"("scene": 0)");
  const size_t to = text.find(R"("meshes")");
  ASSERT_TRUE(from != std::string::npos && to != std::string::npos);
  text.erase(from, to - from);  // no scene, no nodes
  std::ofstream(dir.file("bare.gltf")) << text;
  StatusOr<Mesh> m = read_mesh(dir.file("bare.gltf"));
  ASSERT_TRUE(m.ok()) << m.status().to_string();
  ASSERT_EQ(m->vertex_count(), 8u);
  EXPECT_EQ(m->positions[3], (Vec3f{1, 1, 0}));
  EXPECT_EQ(m->positions[5], (Vec3f{1, 0, 0}));
  EXPECT_EQ(m->triangles[2], (Triangle{5, 7, 4}));  // no mirror, no flip
}

TEST(GltfReader, MalformedInputIsBadInput) {
  test::TempDir dir;
  write_transform_scene(dir);
  StatusOr<std::vector<uint8_t>> good = fmt::read_file(dir.file("scene.gltf"));
  ASSERT_TRUE(good.ok());
  const std::string text(good->begin(), good->end());
  struct Case {
    std::string from, to, what;
  };
  const Case cases[] = {
      {R"("count": 4, "type": "VEC3")", R"("count": 40, "type": "VEC3")", "exceed"},
      {R"("byteOffset": 8, "componentType": 5123, "count": 4)",
       R"("byteOffset": 8, "componentType": 5123, "count": 5)", "exceed"},
      {R"("children": [1])", R"("children": [9])", "node 9"},
      {R"({"version": "2.0"},)", R"({"version": "2.0"}, "x": [}})", "glTF"},
  };
  for (const Case& c : cases) {
    std::string broken = text;
    ASSERT_NE(broken.find(c.from), std::string::npos) << c.from;
    broken.replace(broken.find(c.from), c.from.size(), c.to);
    StatusOr<Mesh> m = read_gltf_bytes(test::bytes_of(broken), dir.file("scene.gltf"), false);
    ASSERT_FALSE(m.ok()) << c.to;
    EXPECT_EQ(m.status().code(), StatusCode::kBadInput) << c.to;
    EXPECT_NE(m.status().message().find(c.what), std::string::npos) << m.status().message();
  }
  // Out-of-range index: the fan refers to vertex 9.
  StatusOr<std::vector<uint8_t>> b = fmt::read_file(dir.file("scene.bin"));
  ASSERT_TRUE(b.ok());
  (*b)[56] = 9;
  ASSERT_TRUE(fmt::write_file_atomic(dir.file("scene.bin"), *b).ok());
  EXPECT_EQ(read_mesh(dir.file("scene.gltf")).status().code(), StatusCode::kBadInput);
}

TEST(GltfReader, EveryTruncatedGlbPrefixFailsCleanly) {
  test::TempDir dir;
  ASSERT_TRUE(write_glb(dir.file("m.glb"), test::square_pyramid()).ok());
  StatusOr<std::vector<uint8_t>> full = fmt::read_file(dir.file("m.glb"));
  ASSERT_TRUE(full.ok());
  for (size_t n = 0; n < full->size(); ++n) {
    const std::vector<uint8_t> prefix(full->begin(), full->begin() + long(n));
    StatusOr<Mesh> m = read_gltf_bytes(prefix, "m.glb", true);
    EXPECT_FALSE(m.ok()) << n;
  }
}

TEST(GlbSceneWriter, WritesMeshesWithColoursOffsetsAndLines) {
  test::TempDir dir;
  const Mesh a = test::square_pyramid();
  std::vector<SceneMesh> meshes(2);
  meshes[0].mesh = &a;
  meshes[0].colors.assign(a.vertex_count(), {1, 0, 0, 1});
  meshes[0].name = "source";
  meshes[1].mesh = &a;
  meshes[1].offset = {3, 0, 0};
  meshes[1].name = "target";
  SceneLines lines;
  lines.segments = {{Vec3f{0, 0, 0}, Vec3f{3, 0, 0}}, {Vec3f{1, 1, 0}, Vec3f{4, 1, 0}}};
  lines.color = {0, 1, 0, 1};
  lines.name = "seeds";
  const std::string path = dir.file("scene.glb");
  ASSERT_TRUE(write_glb_scene(path, meshes, std::span<const SceneLines>(&lines, 1)).ok());
  const json doc = load_glb(path).doc;
  ASSERT_EQ(doc["nodes"].size(), 3u);
  EXPECT_EQ(doc["nodes"][1]["name"], "target");
  EXPECT_EQ(doc["nodes"][1]["translation"].get<std::vector<double>>(),
            (std::vector<double>{3, 0, 0}));
  EXPECT_TRUE(doc["meshes"][0]["primitives"][0]["attributes"].contains("COLOR_0"));
  const json& line_prim = doc["meshes"][2]["primitives"][0];
  EXPECT_EQ(line_prim["mode"], 1);
  EXPECT_EQ(doc["materials"][line_prim["material"].get<int>()]["pbrMetallicRoughness"]
               ["baseColorFactor"]
                   .get<std::vector<double>>(),
            (std::vector<double>{0, 1, 0, 1}));
  StatusOr<Mesh> merged = read_mesh(path);  // lines are skipped, offsets applied
  ASSERT_TRUE(merged.ok()) << merged.status().to_string();
  EXPECT_EQ(merged->triangle_count(), 8u);
  EXPECT_EQ(merged->positions[5 + 1], (Vec3f{4, 0, 0}));

  meshes[1].colors.resize(2);
  EXPECT_EQ(write_glb_scene(path, meshes).code(), StatusCode::kInvalidArgument);
  meshes[1].mesh = nullptr;
  EXPECT_EQ(write_glb_scene(path, meshes).code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace mc
