#include "codec/encoder.h"

#include <chrono>
#include <cmath>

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

double triangle_area(const Mesh& m, const Triangle& t) {
  const Vec3f& a = m.positions[t[0]];
  const Vec3f& b = m.positions[t[1]];
  const Vec3f& c = m.positions[t[2]];
  const double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const double e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  const double x = e1[1] * e2[2] - e1[2] * e2[1], y = e1[2] * e2[0] - e1[0] * e2[2],
               z = e1[0] * e2[1] - e1[1] * e2[0];
  return 0.5 * std::sqrt(x * x + y * y + z * z);
}

// Share of the mesh's area in its first `count` triangles.
double leading_area_fraction(const Mesh& m, size_t count) {
  double lead = 0, total = 0;
  for (size_t f = 0; f < m.triangle_count(); ++f) {
    const double a = triangle_area(m, m.triangles[f]);
    total += a;
    if (f < count) lead += a;
  }
  return total > 0 ? lead / total : 0.0;
}

}  // namespace

struct Encoder::Candidate {
  fmt::FrameType type = fmt::FrameType::kKeyframe;
  std::vector<uint8_t> payload;
  DecodedFrame decoded;
  uint32_t patches = 0, reused_triangles = 0;
  uint64_t remainder_bytes = 0, strip_bytes = 0, predicted_bytes = 0;
  uint32_t weld_radius = 0, weld_exceptions = 0;
  std::string keyframe_reason;
  double encode_seconds = 0, decode_seconds = 0;
};

std::string encoder_name() { return "meshcache " MC_VERSION; }

std::string encoder_settings_json(const EncoderOptions& options) {
  nlohmann::json j;
  j["qp"] = options.keyframe.quantization_bits;
  j["cl"] = options.keyframe.compression_level;
  j["intra"] = options.intra || !options.predictor;
  j["gop"] = options.gop;
  j["predicted_limit"] = options.predicted_limit;
  if (options.predictor) {
    const std::string extra = options.predictor->settings_json();
    if (!extra.empty()) j["predictor"] = nlohmann::json::parse(extra, nullptr, false);
  }
  return j.dump();
}

StatusOr<Encoder> Encoder::create(fmt::ByteSink* sink, const EncoderOptions& options) {
  MC_RETURN_IF_ERROR(validate(options.keyframe));
  if (options.frame_rate_den == 0) return invalid_argument("frame rate denominator is 0");
  if (options.gop == 0) return invalid_argument("--gop must be at least 1");
  if (!(options.predicted_limit > 0.0 && options.predicted_limit <= 1.0))
    return invalid_argument("--predicted-limit must lie in (0, 1]");
  auto writer = std::make_unique<fmt::ContainerWriter>(sink);
  fmt::SequenceHeader header;
  header.frame_rate_num = options.frame_rate_num;
  header.frame_rate_den = options.frame_rate_den;
  header.quantization_bits = uint8_t(options.keyframe.quantization_bits);
  header.compression_level = uint8_t(options.keyframe.compression_level);
  header.gop = (options.intra || !options.predictor) ? 0 : options.gop;
  header.encoder = encoder_name();
  header.settings = encoder_settings_json(options);
  MC_RETURN_IF_ERROR(writer->begin(header));
  return Encoder(sink, std::move(writer), options);
}

Status Encoder::add_frame(const Mesh& frame, FrameStats* stats) {
  if (finished_) return invalid_argument("add_frame after finish");
  MC_RETURN_IF_ERROR(check_frame(frame, frame_count_));
  using Clock = std::chrono::steady_clock;

  Candidate key;
  auto start = Clock::now();
  MC_ASSIGN_OR_RETURN(key.payload, encode_keyframe(frame, options_.keyframe));
  key.encode_seconds = seconds_since(start);
  start = Clock::now();
  MC_ASSIGN_OR_RETURN(Mesh key_mesh, decode_keyframe(key.payload));
  key.decoded = keyframe_state(std::move(key_mesh));
  key.decode_seconds = seconds_since(start);
  const uint64_t draco_bytes = key.payload.size();

  const bool may_predict = options_.predictor && !options_.intra && frame_count_ > 0 &&
                           since_keyframe_ + 1 < options_.gop && !last_.mesh.empty() &&
                           !frame.empty();
  key.keyframe_reason = frame_count_ == 0                             ? "first"
                        : (options_.intra || !options_.predictor)    ? "intra"
                        : frame.empty() || last_.mesh.empty()        ? "empty"
                        : !may_predict                               ? "gop"
                                                                     : "no reuse";
  if (!may_predict) return write(frame, key, draco_bytes, stats);

  Candidate pred;
  pred.type = fmt::FrameType::kPredicted;
  start = Clock::now();
  // A predictor that fails on this frame (messy input it cannot handle) costs the frame its
  // prediction, not the stream: the frame becomes a keyframe and the reason is reported.
  StatusOr<std::optional<PredictedFrame>> planned =
      options_.predictor->predict(last_, frame, options_.keyframe, useful_below(key.payload),
                                  &last_input_);
  // A keyframe written after the predictor tried counts the trying in its encode time.
  const double keyframe_seconds = key.encode_seconds;
  key.encode_seconds += seconds_since(start);
  if (!planned.ok()) {
    key.keyframe_reason = "predictor error: " + planned.status().to_string();
    return write(frame, key, draco_bytes, stats);
  }
  std::optional<PredictedFrame>& plan = *planned;
  if (!plan) return write(frame, key, draco_bytes, stats);
  MC_ASSIGN_OR_RETURN(pred.payload, serialize_predicted_frame(*plan, last_.mesh));
  pred.encode_seconds = seconds_since(start) + keyframe_seconds;
  key.predicted_bytes = pred.payload.size();
  key.remainder_bytes = plan->remainder.size();
  key.strip_bytes = plan->strip.size();
  if (pred.payload.size() >= useful_below(key.payload)) {
    key.keyframe_reason = "smaller";
    return write(frame, key, draco_bytes, stats);
  }
  // Closed loop: decode the payload exactly as the decoder will.
  start = Clock::now();
  MC_ASSIGN_OR_RETURN(pred.decoded, decode_predicted_frame(pred.payload, last_,
                                                           options_.keyframe.quantization_bits,
                                                           fmt::Limits{}.max_elements));
  pred.decode_seconds = seconds_since(start);
  pred.patches = uint32_t(plan->patches.size());
  for (uint32_t l : plan->labels) pred.reused_triangles += l != 0;
  pred.remainder_bytes = plan->remainder.size();
  pred.strip_bytes = plan->strip.size();
  pred.weld_radius = plan->weld_radius;
  pred.weld_exceptions = uint32_t(plan->weld_exceptions.size());
  pred.predicted_bytes = pred.payload.size();
  return write(frame, pred, draco_bytes, stats);
}

Status Encoder::write(const Mesh& frame, Candidate& chosen, uint64_t draco_bytes,
                      FrameStats* stats) {
  const uint64_t before = sink_->size();
  const bool key = chosen.type == fmt::FrameType::kKeyframe;
  const uint32_t reference = key ? frame_count_ : frame_count_ - 1;
  MC_RETURN_IF_ERROR(writer_->add_frame(chosen.type, reference,
                                        uint32_t(chosen.decoded.mesh.vertex_count()),
                                        uint32_t(chosen.decoded.mesh.triangle_count()),
                                        chosen.payload,
                                        key ? 0 : predicted_payload_minor(chosen.payload)));
  bbox_.extend(bounding_box(frame));
  since_keyframe_ = key ? 0 : since_keyframe_ + 1;
  last_ = std::move(chosen.decoded);
  if (options_.predictor) last_input_ = frame;
  if (stats) {
    *stats = FrameStats();
    stats->index = frame_count_;
    stats->type = chosen.type;
    stats->vertices = uint32_t(frame.vertex_count());
    stats->triangles = uint32_t(frame.triangle_count());
    stats->decoded_vertices = uint32_t(last_.mesh.vertex_count());
    stats->decoded_triangles = uint32_t(last_.mesh.triangle_count());
    stats->bytes = sink_->size() - before;
    stats->draco_bytes = draco_bytes;
    stats->encode_seconds = chosen.encode_seconds;
    stats->decode_seconds = chosen.decode_seconds;
    stats->patches = chosen.patches;
    stats->reused_triangles = chosen.reused_triangles;
    stats->reused_area_fraction = leading_area_fraction(last_.mesh, chosen.reused_triangles);
    stats->remainder_bytes = chosen.remainder_bytes;
    stats->strip_bytes = chosen.strip_bytes;
    stats->weld_radius = chosen.weld_radius;
    stats->weld_exceptions = chosen.weld_exceptions;
    stats->predicted_bytes = chosen.predicted_bytes;
    if (key) stats->keyframe_reason = chosen.keyframe_reason;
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
