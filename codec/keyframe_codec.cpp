#include "codec/keyframe_codec.h"

#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/mesh/mesh.h>

#include <cstring>
#include <memory>
#include <string>

namespace mc {
namespace {

std::unique_ptr<draco::Mesh> to_draco(const Mesh& mesh, std::span<const uint32_t> values = {}) {
  auto dm = std::make_unique<draco::Mesh>();
  const uint32_t n = uint32_t(mesh.vertex_count());
  dm->set_num_points(n);
  draco::GeometryAttribute position;
  position.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_FLOAT32, false,
                sizeof(float) * 3, 0);
  const int id = dm->AddAttribute(position, /*identity_mapping=*/true, n);
  draco::PointAttribute* attribute = dm->attribute(id);
  for (uint32_t i = 0; i < n; ++i)
    attribute->SetAttributeValue(draco::AttributeValueIndex(i), mesh.positions[i].data());
  if (!values.empty()) {
    draco::GeometryAttribute generic;
    generic.Init(draco::GeometryAttribute::GENERIC, nullptr, 1, draco::DT_UINT32, false,
                 sizeof(uint32_t), 0);
    const int gid = dm->AddAttribute(generic, /*identity_mapping=*/true, n);
    draco::PointAttribute* ga = dm->attribute(gid);
    for (uint32_t i = 0; i < n; ++i)
      ga->SetAttributeValue(draco::AttributeValueIndex(i), &values[i]);
  }
  dm->SetNumFaces(mesh.triangle_count());
  for (uint32_t f = 0; f < mesh.triangle_count(); ++f) {
    const Triangle& t = mesh.triangles[f];
    dm->SetFace(draco::FaceIndex(f), {draco::PointIndex(t[0]), draco::PointIndex(t[1]),
                                      draco::PointIndex(t[2])});
  }
  return dm;
}

}  // namespace

Status validate(const KeyframeSettings& settings) {
  if (settings.quantization_bits < 1 || settings.quantization_bits > 30)
    return invalid_argument("quantization bits (--qp) must be in 1..30, got " +
                            std::to_string(settings.quantization_bits));
  if (settings.compression_level < 0 || settings.compression_level > 10)
    return invalid_argument("compression level (--cl) must be in 0..10, got " +
                            std::to_string(settings.compression_level));
  return Status();
}

StatusOr<std::vector<uint8_t>> encode_keyframe(const Mesh& mesh,
                                               const KeyframeSettings& settings) {
  return encode_labelled_mesh(mesh, {}, settings);
}

StatusOr<std::vector<uint8_t>> encode_labelled_mesh(const Mesh& mesh,
                                                    std::span<const uint32_t> values,
                                                    const KeyframeSettings& settings) {
  MC_RETURN_IF_ERROR(validate(settings));
  if (!values.empty() && values.size() != mesh.vertex_count())
    return invalid_argument("encode_labelled_mesh: " + std::to_string(values.size()) +
                            " values for " + std::to_string(mesh.vertex_count()) + " vertices");
  if (mesh.empty()) return std::vector<uint8_t>();
  for (const Triangle& t : mesh.triangles)
    for (uint32_t v : t)
      if (v >= mesh.vertex_count())
        return invalid_argument("triangle index " + std::to_string(v) + " out of range (" +
                                std::to_string(mesh.vertex_count()) + " vertices)");
  const std::unique_ptr<draco::Mesh> dm = to_draco(mesh, values);
  draco::Encoder encoder;
  encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION,
                                   settings.quantization_bits);
  const int speed = 10 - settings.compression_level;
  encoder.SetSpeedOptions(speed, speed);
  draco::EncoderBuffer buffer;
  const draco::Status status = encoder.EncodeMeshToBuffer(*dm, &buffer);
  if (!status.ok())
    return internal_error(std::string("Draco could not encode the mesh: ") +
                          status.error_msg());
  return std::vector<uint8_t>(buffer.data(), buffer.data() + buffer.size());
}

namespace {

StatusOr<LabelledMesh> decode_draco(std::span<const uint8_t> payload, uint64_t max_elements,
                                    bool with_values) {
  LabelledMesh out;
  Mesh& mesh = out.mesh;
  if (payload.empty()) return out;
  draco::DecoderBuffer buffer;
  buffer.Init(reinterpret_cast<const char*>(payload.data()), payload.size());
  auto type = draco::Decoder::GetEncodedGeometryType(&buffer);
  if (!type.ok() || type.value() != draco::TRIANGULAR_MESH)
    return corrupt_stream("keyframe payload is not a Draco triangle mesh");
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
  if (!decoded.ok())
    return corrupt_stream(std::string("Draco rejected the keyframe payload: ") +
                          decoded.status().error_msg());
  const draco::Mesh& dm = *decoded.value();
  if (dm.num_points() > max_elements || dm.num_faces() > max_elements)
    return limit_exceeded("keyframe has " + std::to_string(dm.num_points()) + " vertices and " +
                          std::to_string(dm.num_faces()) + " triangles, limit " +
                          std::to_string(max_elements));
  const draco::PointAttribute* position =
      dm.GetNamedAttribute(draco::GeometryAttribute::POSITION);
  if (!position || position->num_components() != 3)
    return corrupt_stream("keyframe payload has no 3-component position attribute");
  mesh.positions.resize(dm.num_points());
  for (uint32_t i = 0; i < dm.num_points(); ++i) {
    if (!position->ConvertValue<float, 3>(position->mapped_index(draco::PointIndex(i)),
                                          mesh.positions[i].data()))
      return corrupt_stream("keyframe position " + std::to_string(i) + " cannot be read");
  }
  if (with_values) {
    const draco::PointAttribute* generic =
        dm.GetNamedAttribute(draco::GeometryAttribute::GENERIC);
    if (!generic || generic->num_components() != 1)
      return corrupt_stream("payload has no one-component generic attribute");
    out.values.resize(dm.num_points());
    for (uint32_t i = 0; i < dm.num_points(); ++i)
      if (!generic->ConvertValue<uint32_t, 1>(generic->mapped_index(draco::PointIndex(i)),
                                              &out.values[i]))
        return corrupt_stream("generic value " + std::to_string(i) + " cannot be read");
  }
  mesh.triangles.resize(dm.num_faces());
  for (uint32_t f = 0; f < dm.num_faces(); ++f) {
    const draco::Mesh::Face& face = dm.face(draco::FaceIndex(f));
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = face[k].value();
      if (v >= dm.num_points())
        return corrupt_stream("keyframe face " + std::to_string(f) + " indexes vertex " +
                              std::to_string(v) + " of " + std::to_string(dm.num_points()));
      mesh.triangles[f][size_t(k)] = v;
    }
  }
  return out;
}

}  // namespace

StatusOr<Mesh> decode_keyframe(std::span<const uint8_t> payload, uint64_t max_elements) {
  MC_ASSIGN_OR_RETURN(LabelledMesh m, decode_draco(payload, max_elements, false));
  return std::move(m.mesh);
}

StatusOr<LabelledMesh> decode_labelled_mesh(std::span<const uint8_t> payload,
                                            uint64_t max_elements) {
  return decode_draco(payload, max_elements, true);
}

}  // namespace mc


