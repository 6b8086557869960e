#include "codec/decoder.h"

#include "codec/keyframe_codec.h"

namespace mc {

StatusOr<Decoder> Decoder::open(std::unique_ptr<fmt::ByteSource> source,
                                const DecoderOptions& options) {
  MC_ASSIGN_OR_RETURN(fmt::ContainerReader reader,
                      fmt::ContainerReader::open(std::move(source), options.limits));
  return Decoder(std::make_unique<fmt::ContainerReader>(std::move(reader)), options);
}

StatusOr<Decoder> Decoder::open_file(const std::string& path, const DecoderOptions& options) {
  MC_ASSIGN_OR_RETURN(std::unique_ptr<fmt::FileSource> source, fmt::FileSource::open(path));
  auto decoder = open(std::move(source), options);
  if (!decoder.ok()) return decoder.status().with_context(path);
  return decoder;
}

StatusOr<Mesh> Decoder::decode_frame(uint32_t index) {
  if (index >= frame_count())
    return invalid_argument("frame " + std::to_string(index) + " does not exist (stream has " +
                            std::to_string(frame_count()) + " frames)");
  const fmt::FrameInfo& info = frames()[index];
  const std::string where = "frame " + std::to_string(index);
  if (info.type != fmt::FrameType::kKeyframe)
    return unsupported_version(where + ": frame type " + std::to_string(int(info.type)) +
                               " is not defined in format 1.0");
  auto payload = reader_->read_frame(index);
  if (!payload.ok()) return payload.status().with_context(where);
  auto mesh = decode_keyframe(*payload, options_.limits.max_elements);
  if (!mesh.ok()) return mesh.status().with_context(where);
  if (mesh->vertex_count() != info.vertex_count || mesh->triangle_count() != info.triangle_count)
    return corrupt_stream(where + ": decoded " + std::to_string(mesh->vertex_count()) +
                          " vertices and " + std::to_string(mesh->triangle_count()) +
                          " triangles, index promises " + std::to_string(info.vertex_count) +
                          " and " + std::to_string(info.triangle_count));
  return mesh;
}

}  // namespace mc
