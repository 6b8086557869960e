#include "codec/encoder.h"

#include <chrono>

#include <nlohmann/json.hpp>

namespace mc {
namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

Status check_frame(const Mesh& frame, uint32_t index) {
  const std::string where = "frame " + std::to_string(index);
  if (frame.vertex_count() > UINT32_MAX || frame.triangle_count() > UINT32_MAX)
    return invalid_argument(where + ": more than 2^32-1 vertices or triangles");
  for (const Vec3f& p : frame.positions)
    for (float c : p)
      if (!std::isfinite(c)) return invalid_argument(where + ": non-finite vertex position");
  return Status();
}

}  // namespace

std::string encoder_name() { return "meshcache " MC_VERSION; }

std::string encoder_settings_json(const EncoderOptions& options) {
  nlohmann::json j;
  j["qp"] = options.keyframe.quantization_bits;
  j["cl"] = options.keyframe.compression_level;
  j["intra"] = options.intra;
  return j.dump();
}

StatusOr<Encoder> Encoder::create(fmt::ByteSink* sink, const EncoderOptions& options) {
  MC_RETURN_IF_ERROR(validate(options.keyframe));
  if (options.frame_rate_den == 0) return invalid_argument("frame rate denominator is 0");
  auto writer = std::make_unique<fmt::ContainerWriter>(sink);
  fmt::SequenceHeader header;
  header.frame_rate_num = options.frame_rate_num;
  header.frame_rate_den = options.frame_rate_den;
  header.quantization_bits = uint8_t(options.keyframe.quantization_bits);
  header.compression_level = uint8_t(options.keyframe.compression_level);
  header.gop = 0;  // v1.0: every frame is a keyframe
  header.encoder = encoder_name();
  header.settings = encoder_settings_json(options);
  MC_RETURN_IF_ERROR(writer->begin(header));
  return Encoder(sink, std::move(writer), options);
}

Status Encoder::add_frame(const Mesh& frame, FrameStats* stats) {
  if (finished_) return invalid_argument("add_frame after finish");
  MC_RETURN_IF_ERROR(check_frame(frame, frame_count_));
  const auto encode_start = std::chrono::steady_clock::now();
  MC_ASSIGN_OR_RETURN(std::vector<uint8_t> payload,
                      encode_keyframe(frame, options_.keyframe));
  const double encode_seconds = seconds_since(encode_start);

  // Closed loop: the decoder's reconstruction is what the stream promises.
  const auto decode_start = std::chrono::steady_clock::now();
  MC_ASSIGN_OR_RETURN(last_decoded_, decode_keyframe(payload));
  const double decode_seconds = seconds_since(decode_start);

  const uint64_t before = sink_->size();
  MC_RETURN_IF_ERROR(writer_->add_frame(fmt::FrameType::kKeyframe, frame_count_,
                                        uint32_t(last_decoded_.vertex_count()),
                                        uint32_t(last_decoded_.triangle_count()), payload));
  bbox_.extend(bounding_box(frame));
  if (stats) {
    stats->index = frame_count_;
    stats->type = fmt::FrameType::kKeyframe;
    stats->vertices = uint32_t(frame.vertex_count());
    stats->triangles = uint32_t(frame.triangle_count());
    stats->decoded_vertices = uint32_t(last_decoded_.vertex_count());
    stats->decoded_triangles = uint32_t(last_decoded_.triangle_count());
    stats->bytes = sink_->size() - before;
    stats->draco_bytes = payload.size();
    stats->encode_seconds = encode_seconds;
    stats->decode_seconds = decode_seconds;
  }
  ++frame_count_;
  return Status();
}

Status Encoder::finish() {
  if (finished_) return invalid_argument("finish called twice");
  finished_ = true;
  if (!options_.metadata_json.empty())
    MC_RETURN_IF_ERROR(writer_->set_metadata(options_.metadata_json));
  return writer_->finish(bbox_.min, bbox_.max);
}

}  // namespace mc
