// GLB writers (glTF 2.0 binary container, §4.4): a single mesh with optional custom vertex
// attributes, a primitive that carries a copied Draco payload (KHR_draco_mesh_compression),
// and multi-mesh debug scenes with vertex colours and line segments. The JSON is built with
// nlohmann::json; the BIN chunk holds every bufferView, each 4-byte aligned (§3.6.2.4).
#include <cstring>
#include <nlohmann/json.hpp>

#include "codec/mesh_io.h"
#include "codec/mesh_io_internal.h"
#include "format/file_io.h"

namespace mc {
namespace {

using nlohmann::json;

constexpr int kFloat = 5126, kUnsignedInt = 5125;
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;
constexpr int kModeLines = 1, kModeTriangles = 4;
constexpr uint32_t kGlbMagic = 0x46546C67, kChunkJson = 0x4E4F534A, kChunkBin = 0x004E4942;
// Application-specific attributes cannot be UNSIGNED_INT (§3.7.2.1): ids go out as floats,
// exact below 2^24.
constexpr uint32_t kMaxFloatExactId = 1u << 24;
static_assert(sizeof(Vec3f) == 12 && sizeof(std::array<float, 4>) == 16, "packed vectors");

// Runs a writer, turning exceptions of nlohmann::json (e.g. a name that is not UTF-8) and
// allocation failures into a Status.
template <typename F>
Status guarded(const std::string& path, F&& write) {
  try {
    return write();
  } catch (const std::bad_alloc&) {
    return limit_exceeded(path + ": out of memory while writing GLB");
  } catch (const std::exception& e) {
    return invalid_argument(path + ": " + e.what());
  }
}

// Collects bufferViews, accessors and the BIN chunk of one GLB.
class GlbBuilder {
 public:
  // Appends `bytes` as a new bufferView (4-byte aligned) and returns its index.
  int add_view(const void* data, size_t bytes, int target) {
    while (bin_.size() % 4 != 0) bin_.push_back(0);
    json view = {{"buffer", 0}, {"byteOffset", bin_.size()}, {"byteLength", bytes}};
    if (target) view["target"] = target;
    const uint8_t* p = static_cast<const uint8_t*>(data);
    bin_.insert(bin_.end(), p, p + bytes);
    views_.push_back(std::move(view));
    return int(views_.size() - 1);
  }
  // Adds an accessor (view < 0: none, as KHR_draco_mesh_compression wants) and returns it.
  int add_accessor(int view, int component_type, size_t count, const char* type,
                   const json& min = nullptr, const json& max = nullptr) {
    json a = {{"componentType", component_type}, {"count", count}, {"type", type}};
    if (view >= 0) a["bufferView"] = view;
    if (!min.is_null()) a["min"] = min;
    if (!max.is_null()) a["max"] = max;
    accessors_.push_back(std::move(a));
    return int(accessors_.size() - 1);
  }
  int add_positions(std::span<const Vec3f> positions);
  int add_floats(const float* values, size_t count, const char* type, int components) {
    const int view = add_view(values, count * size_t(components) * 4, kArrayBuffer);
    return add_accessor(view, kFloat, count, type);
  }
  int add_indices(std::span<const Triangle> triangles) {
    const int view = add_view(triangles.data(), triangles.size() * 12, kElementArrayBuffer);
    return add_accessor(view, kUnsignedInt, triangles.size() * 3, "SCALAR");
  }
  // Serialises `doc` (asset, scene, nodes, meshes, ... set by the caller) with the views,
  // accessors and buffer collected here, and writes the GLB atomically.
  Status write(const std::string& path, json doc);

 private:
  std::vector<uint8_t> bin_;
  json views_ = json::array();
  json accessors_ = json::array();
};

json to_json(const Vec3f& v) { return json::array({v[0], v[1], v[2]}); }

int GlbBuilder::add_positions(std::span<const Vec3f> positions) {
  Box3f box;
  for (const Vec3f& p : positions) box.extend(p);
  const int view = add_view(positions.data(), positions.size() * 12, kArrayBuffer);
  return add_accessor(view, kFloat, positions.size(), "VEC3", to_json(box.min),
                      to_json(box.max));
}

void append_u32(std::vector<uint8_t>& out, uint32_t v) { io::append_le(out, v); }

Status GlbBuilder::write(const std::string& path, json doc) {
  doc["asset"] = {{"version", "2.0"}, {"generator", "meshcache"}};
  while (bin_.size() % 4 != 0) bin_.push_back(0);
  if (!bin_.empty()) {
    doc["buffers"] = json::array({{{"byteLength", bin_.size()}}});
    doc["bufferViews"] = views_;
  }
  if (!accessors_.empty()) doc["accessors"] = accessors_;
  std::string text = doc.dump();
  while (text.size() % 4 != 0) text.push_back(' ');
  const uint64_t total = 12 + 8 + text.size() + (bin_.empty() ? 0 : 8 + bin_.size());
  if (total > UINT32_MAX) return invalid_argument(path + ": GLB would exceed 4 GiB");
  std::vector<uint8_t> out;
  out.reserve(size_t(total));
  append_u32(out, kGlbMagic);
  append_u32(out, 2);
  append_u32(out, uint32_t(total));
  append_u32(out, uint32_t(text.size()));
  append_u32(out, kChunkJson);
  out.insert(out.end(), text.begin(), text.end());
  if (!bin_.empty()) {
    append_u32(out, uint32_t(bin_.size()));
    append_u32(out, kChunkBin);
    out.insert(out.end(), bin_.begin(), bin_.end());
  }
  return fmt::write_file_atomic(path, out);
}

// One primitive of `mesh`: TRIANGLES with indices, or POINTS when it has no triangles.
json mesh_primitive(GlbBuilder& glb, const Mesh& mesh) {
  json prim = {{"attributes", {{"POSITION", glb.add_positions(mesh.positions)}}}};
  if (mesh.triangles.empty()) {
    prim["mode"] = 0;
  } else {
    prim["indices"] = glb.add_indices(mesh.triangles);
    prim["mode"] = kModeTriangles;
  }
  return prim;
}

Status check_glb_extras(const std::string& path, const Mesh& mesh, const VertexExtras& extras) {
  const size_t n = mesh.positions.size();
  if (!extras.ids.empty() && extras.ids.size() != n) {
    return invalid_argument(path + ": vertex id count differs from vertex count");
  }
  if (!extras.velocities.empty() && extras.velocities.size() != n) {
    return invalid_argument(path + ": velocity count differs from vertex count");
  }
  for (uint32_t id : extras.ids) {
    if (id >= kMaxFloatExactId) {
      return invalid_argument(path + ": vertex id " + std::to_string(id) +
                              " >= 2^24 is not exact as a glTF float attribute");
    }
  }
  return Status::ok_status();
}

Status write_glb_unguarded(const std::string& path, const Mesh& mesh, const VertexExtras* extras) {
  MC_RETURN_IF_ERROR(io::check_mesh_for_writing(path, mesh));
  if (extras) MC_RETURN_IF_ERROR(check_glb_extras(path, mesh, *extras));
  GlbBuilder glb;
  json doc = {{"scene", 0}};
  if (mesh.positions.empty()) {
    doc["scenes"] = json::array({{{"nodes", json::array()}}});
    return glb.write(path, std::move(doc));
  }
  json prim = mesh_primitive(glb, mesh);
  if (extras && !extras->ids.empty()) {
    std::vector<float> ids(extras->ids.begin(), extras->ids.end());
    prim["attributes"]["_ID"] = glb.add_floats(ids.data(), ids.size(), "SCALAR", 1);
  }
  if (extras && !extras->velocities.empty()) {
    prim["attributes"]["_VELOCITY"] = glb.add_floats(
        extras->velocities[0].data(), extras->velocities.size(), "VEC3", 3);
  }
  doc["scenes"] = json::array({{{"nodes", {0}}}});
  doc["nodes"] = json::array({{{"mesh", 0}}});
  doc["meshes"] = json::array({{{"primitives", json::array({prim})}}});
  return glb.write(path, std::move(doc));
}

Status write_glb_draco_unguarded(const std::string& path, std::span<const uint8_t> draco_payload,
                                 uint32_t vertex_count, uint32_t triangle_count,
                                 const Box3f& bbox, int position_id) {
  if (draco_payload.empty() || vertex_count == 0 || triangle_count == 0) {
    return invalid_argument(path + ": a Draco GLB needs a payload, vertices and triangles");
  }
  if (!bbox.valid()) return invalid_argument(path + ": a Draco GLB needs a bounding box");
  if (position_id < 0) return invalid_argument(path + ": negative Draco attribute id");
  GlbBuilder glb;
  const int view = glb.add_view(draco_payload.data(), draco_payload.size(), 0);
  const int pos = glb.add_accessor(-1, kFloat, vertex_count, "VEC3", to_json(bbox.min),
                                   to_json(bbox.max));
  const int idx = glb.add_accessor(-1, kUnsignedInt, size_t(triangle_count) * 3, "SCALAR");
  const json ext = {{"KHR_draco_mesh_compression",
                     {{"bufferView", view}, {"attributes", {{"POSITION", position_id}}}}}};
  const json prim = {{"attributes", {{"POSITION", pos}}},
                     {"indices", idx},
                     {"mode", kModeTriangles},
                     {"extensions", ext}};
  json doc = {{"scene", 0},
              {"scenes", json::array({{{"nodes", {0}}}})},
              {"nodes", json::array({{{"mesh", 0}}})},
              {"meshes", json::array({{{"primitives", json::array({prim})}}})},
              {"extensionsUsed", {"KHR_draco_mesh_compression"}},
              {"extensionsRequired", {"KHR_draco_mesh_compression"}}};
  return glb.write(path, std::move(doc));
}

json material(const std::array<float, 4>& color, const std::string& name) {
  return {{"name", name},
          {"doubleSided", true},
          {"pbrMetallicRoughness",
           {{"baseColorFactor", {color[0], color[1], color[2], color[3]}},
            {"metallicFactor", 0.0},
            {"roughnessFactor", 1.0}}}};
}

Status add_scene_mesh(GlbBuilder& glb, const SceneMesh& m, size_t index, json& doc) {
  const std::string name = m.name.empty() ? "mesh_" + std::to_string(index) : m.name;
  if (!m.mesh) return invalid_argument("scene mesh '" + name + "' is null");
  MC_RETURN_IF_ERROR(io::check_mesh_for_writing(name, *m.mesh));
  if (!m.colors.empty() && m.colors.size() != m.mesh->positions.size()) {
    return invalid_argument("scene mesh '" + name + "': colour count differs from vertex count");
  }
  json node = {{"name", name}, {"translation", {m.offset[0], m.offset[1], m.offset[2]}}};
  if (!m.mesh->positions.empty()) {
    json prim = mesh_primitive(glb, *m.mesh);
    prim["material"] = 0;
    if (!m.colors.empty()) {
      prim["attributes"]["COLOR_0"] =
          glb.add_floats(m.colors[0].data(), m.colors.size(), "VEC4", 4);
    }
    node["mesh"] = doc["meshes"].size();
    doc["meshes"].push_back({{"name", name}, {"primitives", json::array({prim})}});
  }
  doc["scenes"][0]["nodes"].push_back(doc["nodes"].size());
  doc["nodes"].push_back(std::move(node));
  return Status::ok_status();
}

void add_scene_lines(GlbBuilder& glb, const SceneLines& l, size_t index, json& doc) {
  const std::string name = l.name.empty() ? "lines_" + std::to_string(index) : l.name;
  json node = {{"name", name}};
  if (!l.segments.empty()) {
    std::vector<Vec3f> points;
    points.reserve(l.segments.size() * 2);
    for (const auto& s : l.segments) {
      points.push_back(s[0]);
      points.push_back(s[1]);
    }
    doc["materials"].push_back(material(l.color, name));
    const json prim = {{"attributes", {{"POSITION", glb.add_positions(points)}}},
                       {"mode", kModeLines},
                       {"material", doc["materials"].size() - 1}};
    node["mesh"] = doc["meshes"].size();
    doc["meshes"].push_back({{"name", name}, {"primitives", json::array({prim})}});
  }
  doc["scenes"][0]["nodes"].push_back(doc["nodes"].size());
  doc["nodes"].push_back(std::move(node));
}

Status write_glb_scene_unguarded(const std::string& path, std::span<const SceneMesh> meshes,
                                 std::span<const SceneLines> lines) {
  for (const SceneLines& l : lines) {
    for (const auto& s : l.segments) {
      if (!io::is_finite(s[0]) || !io::is_finite(s[1])) {
        return invalid_argument(path + ": non-finite line segment in '" + l.name + "'");
      }
    }
  }
  GlbBuilder glb;
  json doc = {{"scene", 0},
              {"scenes", json::array({{{"nodes", json::array()}}})},
              {"nodes", json::array()},
              {"meshes", json::array()},
              {"materials", json::array({material({1, 1, 1, 1}, "vertex colours")})}};
  for (size_t i = 0; i < meshes.size(); ++i) {
    MC_RETURN_IF_ERROR(add_scene_mesh(glb, meshes[i], i, doc).with_context(path));
  }
  for (size_t i = 0; i < lines.size(); ++i) add_scene_lines(glb, lines[i], i, doc);
  if (doc["meshes"].empty()) doc.erase("meshes");
  return glb.write(path, std::move(doc));
}

}  // namespace

Status write_glb(const std::string& path, const Mesh& mesh, const VertexExtras* extras) {
  return guarded(path, [&] { return write_glb_unguarded(path, mesh, extras); });
}

Status write_glb_draco(const std::string& path, std::span<const uint8_t> draco_payload,
                       uint32_t vertex_count, uint32_t triangle_count, const Box3f& bbox,
                       int position_id) {
  return guarded(path, [&] {
    return write_glb_draco_unguarded(path, draco_payload, vertex_count, triangle_count, bbox,
                                     position_id);
  });
}

Status write_glb_scene(const std::string& path, std::span<const SceneMesh> meshes,
                       std::span<const SceneLines> lines) {
  return guarded(path, [&] { return write_glb_scene_unguarded(path, meshes, lines); });
}

}  // namespace mc
