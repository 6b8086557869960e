// glTF 2.0 / GLB reader on top of tinygltf (Debian's libtinygltf, which parses the JSON and
// the GLB container but decodes neither images, which we skip, nor Draco). Every primitive
// of every mesh instanced by the default scene's node tree (all root nodes when there is no
// scene) with mode TRIANGLES, TRIANGLE_STRIP or TRIANGLE_FAN is transformed by its node's
// world matrix (glTF 2.0 §3.5.2-3.5.3: matrix, or T * R * S) and merged into one Mesh; a
// negative-determinant transform flips the winding back (§3.7.2.1). Primitives with
// KHR_draco_mesh_compression are decoded with draco::Decoder from the extension's bufferView,
// taking the POSITION attribute by the extension's attribute id. Every accessor is checked
// against its bufferView and buffer before it is read.
//
// tinygltf (the Debian package's header) is compiled into this file under a private namespace
// instead of linking libtinygltf.so: Debian's libdraco.so.7 exports its own, differently laid
// out copy of tinygltf, and in an executable linking both, every tinygltf:: call binds to
// whichever library the dynamic linker sees first (draco's, with CMake's link order), which
// then reads the loader's fields at the wrong offsets. Images are neither decoded nor loaded;
// external buffers are read through our own bounded file callbacks.
#include <cmath>
#include <cstring>
#include <filesystem>
#include <optional>

#include "codec/mesh_io.h"
#include "codec/mesh_io_internal.h"
#include "draco/compression/decode.h"
#include "format/file_io.h"

#define tinygltf mc_tinygltf
#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>
#undef tinygltf
namespace tinygltf = mc_tinygltf;

namespace mc {
namespace {

using Mat4 = std::array<double, 16>;  // column-major, as glTF stores it

constexpr Mat4 kIdentity = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
constexpr int kMaxNodeDepth = 64;
constexpr int kTriangles = 4, kTriangleStrip = 5, kTriangleFan = 6;

Mat4 multiply(const Mat4& a, const Mat4& b) {
  Mat4 r{};
  for (int c = 0; c < 4; ++c) {
    for (int row = 0; row < 4; ++row) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += a[k * 4 + row] * b[c * 4 + k];
      r[c * 4 + row] = s;
    }
  }
  return r;
}

// The node's local matrix: `matrix` if given, else translation * rotation * scale.
Mat4 local_matrix(const tinygltf::Node& node) {
  if (node.matrix.size() == 16) {
    Mat4 m;
    std::copy(node.matrix.begin(), node.matrix.end(), m.begin());
    return m;
  }
  const double x = node.rotation.size() == 4 ? node.rotation[0] : 0;
  const double y = node.rotation.size() == 4 ? node.rotation[1] : 0;
  const double z = node.rotation.size() == 4 ? node.rotation[2] : 0;
  const double w = node.rotation.size() == 4 ? node.rotation[3] : 1;
  const double sx = node.scale.size() == 3 ? node.scale[0] : 1;
  const double sy = node.scale.size() == 3 ? node.scale[1] : 1;
  const double sz = node.scale.size() == 3 ? node.scale[2] : 1;
  Mat4 m = {(1 - 2 * (y * y + z * z)) * sx, 2 * (x * y + z * w) * sx, 2 * (x * z - y * w) * sx, 0,
            2 * (x * y - z * w) * sy, (1 - 2 * (x * x + z * z)) * sy, 2 * (y * z + x * w) * sy, 0,
            2 * (x * z + y * w) * sz, 2 * (y * z - x * w) * sz, (1 - 2 * (x * x + y * y)) * sz, 0,
            0, 0, 0, 1};
  if (node.translation.size() == 3) {
    m[12] = node.translation[0];
    m[13] = node.translation[1];
    m[14] = node.translation[2];
  }
  return m;
}

double determinant3(const Mat4& m) {
  return m[0] * (m[5] * m[10] - m[9] * m[6]) - m[4] * (m[1] * m[10] - m[9] * m[2]) +
         m[8] * (m[1] * m[6] - m[5] * m[2]);
}

Vec3f transform(const Mat4& m, const Vec3f& p) {
  Vec3f r;
  for (int row = 0; row < 3; ++row) {
    r[row] = float(m[row] * p[0] + m[4 + row] * p[1] + m[8 + row] * p[2] + m[12 + row]);
  }
  return r;
}

// A bounds-checked view of an accessor's elements.
struct AccessorView {
  const uint8_t* data = nullptr;
  size_t count = 0;
  size_t stride = 0;
  int component_type = 0;
  int components = 0;
  bool normalized = false;
};

class GltfReader {
 public:
  GltfReader(const tinygltf::Model& model, std::string_view name, ReadReport* report,
             VertexExtras* extras)
      : model_(model), name_(name), report_(report), extras_(extras) {}
  StatusOr<Mesh> read();

 private:
  Status visit_node(int index, const Mat4& parent, int depth);
  Status add_primitive(const tinygltf::Primitive& prim, const Mat4& world, int mesh_index);
  Status read_plain(const tinygltf::Primitive& prim, std::vector<Vec3f>* positions,
                    std::vector<uint32_t>* indices);
  Status read_draco(const tinygltf::Value& ext, std::vector<Vec3f>* positions,
                    std::vector<uint32_t>* indices);
  StatusOr<AccessorView> view(int accessor_index) const;
  Status read_floats(int accessor_index, int components, std::vector<float>* out) const;
  Status read_extras(const tinygltf::Primitive& prim, size_t vertex_count);
  void count_dropped(const tinygltf::Primitive& prim);
  Status fail(std::string_view what) const { return io::bad_input_in(name_, what); }

  const tinygltf::Model& model_;
  std::string_view name_;
  ReadReport* report_;
  VertexExtras* extras_;
  Mesh mesh_;
};

size_t component_size(int type) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;
  }
}

StatusOr<AccessorView> GltfReader::view(int accessor_index) const {
  if (accessor_index < 0 || size_t(accessor_index) >= model_.accessors.size()) {
    return fail("accessor " + std::to_string(accessor_index) + " does not exist");
  }
  const tinygltf::Accessor& a = model_.accessors[accessor_index];
  const std::string what = "accessor " + std::to_string(accessor_index);
  if (a.sparse.isSparse) return fail(what + ": sparse accessors are not supported");
  AccessorView v;
  v.count = a.count;
  v.component_type = a.componentType;
  v.components = tinygltf::GetNumComponentsInType(uint32_t(a.type));
  v.normalized = a.normalized;
  const size_t csize = component_size(a.componentType);
  if (csize == 0 || v.components <= 0) return fail(what + ": bad component type or type");
  const size_t element = csize * size_t(v.components);
  if (a.bufferView < 0 || size_t(a.bufferView) >= model_.bufferViews.size()) {
    return fail(what + ": no valid bufferView");
  }
  const tinygltf::BufferView& bv = model_.bufferViews[a.bufferView];
  if (bv.buffer < 0 || size_t(bv.buffer) >= model_.buffers.size()) {
    return fail(what + ": bufferView has no valid buffer");
  }
  const std::vector<unsigned char>& buf = model_.buffers[bv.buffer].data;
  if (bv.byteOffset > buf.size() || bv.byteLength > buf.size() - bv.byteOffset) {
    return fail(what + ": bufferView exceeds its buffer");
  }
  v.stride = bv.byteStride ? bv.byteStride : element;
  if (v.stride < element) return fail(what + ": byteStride smaller than an element");
  if (v.count > 0) {
    const uint64_t span = uint64_t(a.byteOffset) + uint64_t(v.stride) * (v.count - 1) + element;
    if (v.count > bv.byteLength || span > bv.byteLength) {
      return fail(what + ": " + std::to_string(v.count) + " elements exceed the bufferView");
    }
  }
  v.data = buf.data() + bv.byteOffset + a.byteOffset;
  return v;
}

Status GltfReader::read_floats(int accessor_index, int components,
                               std::vector<float>* out) const {
  MC_ASSIGN_OR_RETURN(AccessorView v, view(accessor_index));
  if (v.component_type != TINYGLTF_COMPONENT_TYPE_FLOAT || v.components != components) {
    return fail("accessor " + std::to_string(accessor_index) + ": expected " +
                std::to_string(components) + " floats per element");
  }
  out->resize(v.count * size_t(components));
  for (size_t i = 0; i < v.count; ++i) {
    std::memcpy(out->data() + i * components, v.data + i * v.stride, 4 * size_t(components));
  }
  return Status::ok_status();
}

Status read_index_values(const AccessorView& v, std::vector<uint32_t>* out) {
  out->resize(v.count);
  for (size_t i = 0; i < v.count; ++i) {
    const uint8_t* p = v.data + i * v.stride;
    if (v.component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE) {
      (*out)[i] = p[0];
    } else if (v.component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) {
      uint16_t x;
      std::memcpy(&x, p, 2);
      (*out)[i] = x;
    } else {
      std::memcpy(&(*out)[i], p, 4);
    }
  }
  return Status::ok_status();
}

Status GltfReader::read_plain(const tinygltf::Primitive& prim, std::vector<Vec3f>* positions,
                              std::vector<uint32_t>* indices) {
  const auto it = prim.attributes.find("POSITION");
  if (it == prim.attributes.end()) return fail("primitive without POSITION");
  std::vector<float> xyz;
  MC_RETURN_IF_ERROR(read_floats(it->second, 3, &xyz));
  positions->resize(xyz.size() / 3);
  std::memcpy(positions->data(), xyz.data(), xyz.size() * sizeof(float));
  if (prim.indices < 0) {
    indices->resize(positions->size());
    for (size_t i = 0; i < indices->size(); ++i) (*indices)[i] = uint32_t(i);
    return Status::ok_status();
  }
  MC_ASSIGN_OR_RETURN(AccessorView v, view(prim.indices));
  const int t = v.component_type;
  if (v.components != 1 || (t != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
                            t != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
                            t != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)) {
    return fail("indices accessor must be SCALAR unsigned byte, short or int");
  }
  return read_index_values(v, indices);
}

Status GltfReader::read_draco(const tinygltf::Value& ext, std::vector<Vec3f>* positions,
                              std::vector<uint32_t>* indices) {
  const tinygltf::Value& bv_value = ext.Get("bufferView");
  const tinygltf::Value& pos_value = ext.Get("attributes").Get("POSITION");
  if (!bv_value.IsInt() || !pos_value.IsInt()) {
    return fail("KHR_draco_mesh_compression without bufferView or POSITION attribute id");
  }
  const int bv_index = bv_value.GetNumberAsInt();
  if (bv_index < 0 || size_t(bv_index) >= model_.bufferViews.size()) {
    return fail("KHR_draco_mesh_compression: bufferView does not exist");
  }
  const tinygltf::BufferView& bv = model_.bufferViews[bv_index];
  if (bv.buffer < 0 || size_t(bv.buffer) >= model_.buffers.size()) {
    return fail("KHR_draco_mesh_compression: bufferView has no valid buffer");
  }
  const std::vector<unsigned char>& buf = model_.buffers[bv.buffer].data;
  if (bv.byteOffset > buf.size() || bv.byteLength > buf.size() - bv.byteOffset) {
    return fail("KHR_draco_mesh_compression: bufferView exceeds its buffer");
  }
  draco::DecoderBuffer in;
  in.Init(reinterpret_cast<const char*>(buf.data() + bv.byteOffset), bv.byteLength);
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&in);
  if (!decoded.ok()) {
    return fail("Draco decoding failed: " + decoded.status().error_msg_string());
  }
  const std::unique_ptr<draco::Mesh> dm = std::move(decoded).value();
  const draco::PointAttribute* att =
      dm->GetAttributeByUniqueId(uint32_t(pos_value.GetNumberAsInt()));
  if (!att || att->num_components() < 3) {
    return fail("KHR_draco_mesh_compression: no 3-component attribute with the POSITION id");
  }
  positions->resize(dm->num_points());
  for (uint32_t i = 0; i < dm->num_points(); ++i) {
    float v[3];
    if (!att->ConvertValue<float>(att->mapped_index(draco::PointIndex(i)), 3, v)) {
      return fail("Draco POSITION attribute cannot be read as floats");
    }
    (*positions)[i] = {v[0], v[1], v[2]};
  }
  indices->resize(size_t(dm->num_faces()) * 3);
  for (uint32_t f = 0; f < dm->num_faces(); ++f) {
    const draco::Mesh::Face& face = dm->face(draco::FaceIndex(f));
    for (int c = 0; c < 3; ++c) (*indices)[size_t(f) * 3 + c] = face[c].value();
  }
  return Status::ok_status();
}

// Turns mode-specific index lists into triangles (glTF 2.0 §3.7.2.1, topology types).
Status triangulate(int mode, const std::vector<uint32_t>& idx, std::vector<Triangle>* out,
                   std::string_view name) {
  if (mode == kTriangles) {
    if (idx.size() % 3 != 0) return io::bad_input_in(name, "TRIANGLES index count not a multiple of 3");
    for (size_t i = 0; i + 2 < idx.size(); i += 3) out->push_back({idx[i], idx[i + 1], idx[i + 2]});
  } else if (mode == kTriangleStrip) {
    for (size_t i = 0; i + 2 < idx.size(); ++i) {
      out->push_back({idx[i], idx[i + 1 + i % 2], idx[i + 2 - i % 2]});
    }
  } else if (mode == kTriangleFan) {
    for (size_t i = 1; i + 1 < idx.size(); ++i) out->push_back({idx[i], idx[i + 1], idx[0]});
  }
  return Status::ok_status();
}

void GltfReader::count_dropped(const tinygltf::Primitive& prim) {
  if (!report_) return;
  for (const auto& [semantic, accessor] : prim.attributes) {
    uint64_t n = 0;
    if (accessor >= 0 && size_t(accessor) < model_.accessors.size()) {
      n = model_.accessors[accessor].count;
    }
    if (semantic == "NORMAL") report_->dropped_normals += n;
    else if (semantic.rfind("TEXCOORD_", 0) == 0) report_->dropped_texcoords += n;
    else if (semantic.rfind("COLOR_", 0) == 0) report_->dropped_colors += n;
  }
}

Status GltfReader::read_extras(const tinygltf::Primitive& prim, size_t vertex_count) {
  if (!extras_) return Status::ok_status();
  const auto id = prim.attributes.find("_ID");
  const auto vel = prim.attributes.find("_VELOCITY");
  std::vector<float> values;
  if (id != prim.attributes.end()) {
    MC_RETURN_IF_ERROR(read_floats(id->second, 1, &values));
    if (values.size() != vertex_count) return fail("_ID count differs from POSITION count");
    for (float f : values) {
      if (!(f >= 0 && f < 16777216.0f && f == std::floor(f))) return fail("_ID not a vertex id");
      extras_->ids.push_back(uint32_t(f));
    }
  }
  if (vel != prim.attributes.end()) {
    MC_RETURN_IF_ERROR(read_floats(vel->second, 3, &values));
    if (values.size() != vertex_count * 3) return fail("_VELOCITY count differs from POSITION count");
    for (size_t i = 0; i < vertex_count; ++i) {
      extras_->velocities.push_back({values[3 * i], values[3 * i + 1], values[3 * i + 2]});
    }
  }
  return Status::ok_status();
}

Status GltfReader::add_primitive(const tinygltf::Primitive& prim, const Mat4& world,
                                 int mesh_index) {
  if (prim.mode != kTriangles && prim.mode != kTriangleStrip && prim.mode != kTriangleFan) {
    if (report_) ++report_->skipped_lines;
    io::add_warning(report_, std::string(name_) + ": mesh " + std::to_string(mesh_index) +
                                 ": skipped a primitive of mode " + std::to_string(prim.mode));
    return Status::ok_status();
  }
  std::vector<Vec3f> positions;
  std::vector<uint32_t> indices;
  const auto draco = prim.extensions.find("KHR_draco_mesh_compression");
  if (draco != prim.extensions.end()) {
    MC_RETURN_IF_ERROR(read_draco(draco->second, &positions, &indices));
  } else {
    MC_RETURN_IF_ERROR(read_plain(prim, &positions, &indices));
    MC_RETURN_IF_ERROR(read_extras(prim, positions.size()));
  }
  count_dropped(prim);
  const uint64_t base = mesh_.positions.size();
  if (base + positions.size() > UINT32_MAX) return fail("more than 2^32-1 vertices");
  for (uint32_t i : indices) {
    if (i >= positions.size()) {
      return fail("mesh " + std::to_string(mesh_index) + ": index " + std::to_string(i) +
                  " out of range (" + std::to_string(positions.size()) + " vertices)");
    }
  }
  for (const Vec3f& p : positions) {
    const Vec3f q = transform(world, p);
    if (!io::is_finite(q)) {
      return fail("mesh " + std::to_string(mesh_index) + ": non-finite vertex position");
    }
    mesh_.positions.push_back(q);
  }
  const size_t first = mesh_.triangles.size();
  MC_RETURN_IF_ERROR(triangulate(prim.mode, indices, &mesh_.triangles, name_));
  const bool flip = determinant3(world) < 0;
  for (size_t t = first; t < mesh_.triangles.size(); ++t) {
    Triangle& tri = mesh_.triangles[t];
    for (uint32_t& i : tri) i += uint32_t(base);
    if (flip) std::swap(tri[1], tri[2]);
  }
  return Status::ok_status();
}

Status GltfReader::visit_node(int index, const Mat4& parent, int depth) {
  if (index < 0 || size_t(index) >= model_.nodes.size()) {
    return fail("node " + std::to_string(index) + " does not exist");
  }
  if (depth > kMaxNodeDepth) return fail("node hierarchy deeper than 64 (or cyclic)");
  const tinygltf::Node& node = model_.nodes[index];
  const Mat4 world = multiply(parent, local_matrix(node));
  if (node.mesh >= 0) {
    if (size_t(node.mesh) >= model_.meshes.size()) return fail("node refers to a missing mesh");
    for (const tinygltf::Primitive& prim : model_.meshes[node.mesh].primitives) {
      MC_RETURN_IF_ERROR(add_primitive(prim, world, node.mesh));
    }
  }
  for (int child : node.children) MC_RETURN_IF_ERROR(visit_node(child, world, depth + 1));
  return Status::ok_status();
}

StatusOr<Mesh> GltfReader::read() {
  std::vector<int> roots;
  if (!model_.scenes.empty()) {
    const int s = model_.defaultScene >= 0 ? model_.defaultScene : 0;
    if (size_t(s) >= model_.scenes.size()) return fail("default scene does not exist");
    roots = model_.scenes[s].nodes;
  } else {
    std::vector<bool> is_child(model_.nodes.size(), false);
    for (const tinygltf::Node& n : model_.nodes) {
      for (int c : n.children) {
        if (c >= 0 && size_t(c) < is_child.size()) is_child[c] = true;
      }
    }
    for (size_t i = 0; i < model_.nodes.size(); ++i) {
      if (!is_child[i]) roots.push_back(int(i));
    }
  }
  for (int r : roots) MC_RETURN_IF_ERROR(visit_node(r, kIdentity, 0));
  if (model_.nodes.empty()) {  // meshes without any node: take them untransformed
    for (size_t i = 0; i < model_.meshes.size(); ++i) {
      for (const tinygltf::Primitive& prim : model_.meshes[i].primitives) {
        MC_RETURN_IF_ERROR(add_primitive(prim, kIdentity, int(i)));
      }
    }
  }
  // Extras are kept only where every merged primitive had them.
  if (extras_ && extras_->ids.size() != mesh_.positions.size()) extras_->ids.clear();
  if (extras_ && extras_->velocities.size() != mesh_.positions.size()) {
    extras_->velocities.clear();
  }
  return std::move(mesh_);
}

// Images are not needed: accept them without decoding.
bool skip_image(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                const unsigned char*, int, void*) {
  return true;
}

// External buffers of a .gltf are read with a size limit; paths are not shell-expanded.
constexpr uint64_t kMaxExternalBufferBytes = uint64_t(1) << 31;

bool fs_file_exists(const std::string& path, void*) {
  std::error_code ec;
  return std::filesystem::is_regular_file(path, ec);
}

std::string fs_expand_path(const std::string& path, void*) { return path; }

bool fs_read_file(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                  void*) {
  StatusOr<std::vector<uint8_t>> bytes = fmt::read_file(path, kMaxExternalBufferBytes);
  if (!bytes.ok()) {
    if (err) *err += bytes.status().message() + "\n";
    return false;
  }
  *out = std::move(bytes).value();
  return true;
}

bool fs_write_file(std::string* err, const std::string&, const std::vector<unsigned char>&,
                   void*) {
  if (err) *err += "writing is not supported by the reader\n";
  return false;
}

// tinygltf 2.7 rejects a primitive whose indices accessor has no bufferView, which is what
// KHR_draco_mesh_compression prescribes (the indices live in the Draco payload). Such
// "indices" are dropped from the JSON before tinygltf sees it; the Draco mesh supplies them.
bool drop_draco_indices(nlohmann::json& doc) {
  bool changed = false;
  if (!doc.is_object() || !doc.contains("meshes") || !doc["meshes"].is_array()) return false;
  const nlohmann::json* accessors =
      doc.contains("accessors") && doc["accessors"].is_array() ? &doc["accessors"] : nullptr;
  for (nlohmann::json& mesh : doc["meshes"]) {
    if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array()) {
      continue;
    }
    for (nlohmann::json& prim : mesh["primitives"]) {
      if (!prim.is_object() || !prim.contains("indices") || !prim["indices"].is_number_unsigned() ||
          !prim.contains("extensions") || !prim["extensions"].is_object() ||
          !prim["extensions"].contains("KHR_draco_mesh_compression")) {
        continue;
      }
      const size_t a = prim["indices"].get<size_t>();
      if (accessors && a < accessors->size() && (*accessors)[a].is_object() &&
          (*accessors)[a].contains("bufferView")) {
        continue;
      }
      prim.erase("indices");
      changed = true;
    }
  }
  return changed;
}

uint32_t load_le32(const uint8_t* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}

// Returns the input rewritten by drop_draco_indices, or nothing when it needs no change (or
// is malformed: tinygltf then reports the error).
std::optional<std::vector<uint8_t>> prepare_for_tinygltf(std::span<const uint8_t> bytes,
                                                         bool is_binary) {
  const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  if (text.find("KHR_draco_mesh_compression") == std::string_view::npos) return std::nullopt;
  size_t json_at = 0, json_len = bytes.size();
  if (is_binary) {
    if (bytes.size() < 20 || load_le32(bytes.data() + 16) != 0x4E4F534Au) return std::nullopt;
    json_at = 20;
    json_len = load_le32(bytes.data() + 12);
    if (json_len > bytes.size() - 20) return std::nullopt;
  }
  nlohmann::json doc = nlohmann::json::parse(bytes.begin() + long(json_at),
                                             bytes.begin() + long(json_at + json_len), nullptr,
                                             /*allow_exceptions=*/false);
  if (doc.is_discarded() || !drop_draco_indices(doc)) return std::nullopt;
  std::string json_text = doc.dump();
  if (!is_binary) return std::vector<uint8_t>(json_text.begin(), json_text.end());
  while (json_text.size() % 4 != 0) json_text.push_back(' ');
  const std::span<const uint8_t> rest = bytes.subspan(json_at + json_len);
  std::vector<uint8_t> out;
  const uint64_t total = 20 + json_text.size() + rest.size();
  if (total > UINT32_MAX) return std::nullopt;
  out.reserve(size_t(total));
  for (uint32_t v : {0x46546C67u, 2u, uint32_t(total), uint32_t(json_text.size()), 0x4E4F534Au}) {
    io::append_le(out, v);
  }
  out.insert(out.end(), json_text.begin(), json_text.end());
  out.insert(out.end(), rest.begin(), rest.end());
  return out;
}

}  // namespace

StatusOr<Mesh> read_gltf_bytes(std::span<const uint8_t> bytes, std::string_view name,
                               bool is_binary, ReadReport* report, VertexExtras* extras) {
  try {
    if (extras) *extras = VertexExtras{};
    if (bytes.size() > UINT32_MAX) return limit_exceeded(std::string(name) + ": glTF over 4 GiB");
    const std::optional<std::vector<uint8_t>> prepared = prepare_for_tinygltf(bytes, is_binary);
    if (prepared) bytes = *prepared;
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(&skip_image, nullptr);
    loader.SetFsCallbacks({&fs_file_exists, &fs_expand_path, &fs_read_file, &fs_write_file,
                           nullptr});
    tinygltf::Model model;
    std::string err, warn;
    const std::string base_dir = std::filesystem::path(name).parent_path().string();
    const bool ok =
        is_binary
            ? loader.LoadBinaryFromMemory(&model, &err, &warn, bytes.data(),
                                          unsigned(bytes.size()), base_dir)
            : loader.LoadASCIIFromString(&model, &err, &warn,
                                         reinterpret_cast<const char*>(bytes.data()),
                                         unsigned(bytes.size()), base_dir);
    if (!warn.empty()) io::add_warning(report, std::string(name) + ": " + warn);
    if (!ok) return io::bad_input_in(name, "glTF: " + (err.empty() ? std::string("unreadable") : err));
    GltfReader reader(model, name, report, extras);
    return reader.read();
  } catch (const std::bad_alloc&) {
    return limit_exceeded(std::string(name) + ": out of memory while reading glTF");
  } catch (const std::exception& e) {
    return io::bad_input_in(name, std::string("glTF: ") + e.what());
  }
}

}  // namespace mc
