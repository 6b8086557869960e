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
  MC_RETURN_IF_ERROR(advance_to(index));
  return cached_.mesh;
}

StatusOr<DecodedFrame> Decoder::decode_frame_state(uint32_t index) {
  MC_RETURN_IF_ERROR(advance_to(index));
  return cached_;
}

Status Decoder::advance_to(uint32_t index) {
  if (index >= frame_count())
    return invalid_argument("frame " + std::to_string(index) + " does not exist (stream has " +
                            std::to_string(frame_count()) + " frames)");
  const uint32_t keyframe = reader_->keyframe_at_or_before(index);
  uint32_t next = keyframe;
  if (cached_index_ && *cached_index_ >= keyframe && *cached_index_ <= index) {
    if (*cached_index_ == index) return Status();
    next = *cached_index_ + 1;
  }
  for (; next <= index; ++next) {
    const bool predicted = frames()[next].type == fmt::FrameType::kPredicted;
    auto frame = decode_one(next, predicted ? &cached_ : nullptr);
    cached_index_.reset();
    if (!frame.ok()) return frame.status();
    cached_ = std::move(*frame);
    cached_index_ = next;
  }
  return Status();
}

StatusOr<DecodedFrame> Decoder::decode_one(uint32_t index, const DecodedFrame* reference) {
  const fmt::FrameInfo& info = frames()[index];
  const std::string where = "frame " + std::to_string(index);
  auto payload = reader_->read_frame(index);
  if (!payload.ok()) return payload.status().with_context(where);
  StatusOr<DecodedFrame> frame = internal_error(where + ": not decoded");
  if (info.type == fmt::FrameType::kKeyframe) {
    auto mesh = decode_keyframe(*payload, options_.limits.max_elements);
    if (!mesh.ok()) return mesh.status().with_context(where);
    frame = keyframe_state(std::move(*mesh));
  } else {
    if (!reference) return internal_error(where + ": predicted frame without its reference");
    frame = decode_predicted_frame(*payload, *reference, header().quantization_bits,
                                   options_.limits.max_elements, reader_->format_minor());
    if (!frame.ok()) return frame.status().with_context(where);
  }
  const Mesh& mesh = frame->mesh;
  if (mesh.vertex_count() != info.vertex_count || mesh.triangle_count() != info.triangle_count)
    return corrupt_stream(where + ": decoded " + std::to_string(mesh.vertex_count()) +
                          " vertices and " + std::to_string(mesh.triangle_count()) +
                          " triangles, index promises " + std::to_string(info.vertex_count) +
                          " and " + std::to_string(info.triangle_count));
  return frame;
}

}  // namespace mc
