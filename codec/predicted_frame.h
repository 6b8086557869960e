// Predicted frames (formats 1.1 to 1.8, spec/FORMAT.md "Predicted frame payload"): a frame
// rebuilt from the decoded frame before it. Reference triangles are reused in patches (each
// patch a set of reference triangles the matcher mapped bijectively onto the new frame, thesis
// ch. 4-5); each patch moves rigidly and each of its vertices then moves by a quantized
// residual, along the vertex normal or as a vector; what no patch covers (the remainder, with
// the seam that joins it to the reused region) is a Draco mesh whose seam vertices are welded
// to reused vertices: by a weld attribute (one value per point), or since format 1.3 by
// position (a plain Draco mesh whose points within a coded radius of a reused boundary vertex
// are that vertex, with a coded list of the points where that rule is overridden, "Weld
// rule"); since format 1.4 the seam's fill triangles may be left to the decoder, which cuts
// them by the fill rule (codec/seam_fill.h), and since format 1.5 the remainder triangles that
// touch the reused region may be coded as a strip of references to decoded vertices
// (codec/seam_strip.h); since format 1.6 the labels (which patch reuses each reference
// triangle) may be coded against their neighbours (codec/label_coder.h) instead of as runs,
// and since format 1.7 as which triangles are reused and seeds that the decoder floods over
// them (codec/region_flood.h); since format 1.8 the reused region may be refined by splits of
// its triangles before the remainder is welded (codec/reuse_split.h). This file is the shared
// part: the payload's
// syntax and its decoding process. The residuals are coded as deltas from a prediction, range-coded
// with contexts since format 1.2 (codec/residual_coder.h), zstd-compressed varints in 1.1 payloads
// (still decoded). The decoder needs nothing else; the encoder (codec/frame_predictor) fills a
// PredictedFrame, codes its remainder with encode_welded_remainder() and checks the frame by
// decoding it with reconstruct_predicted().
//
// Everything here is deterministic: integer syntax, and the reconstruction's floating point
// in a fixed order in double precision (the codec is compiled with -ffp-contract=off), so the
// encoder's reconstruction and the decoder's output are the same bytes.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "base/status.h"
#include "codec/keyframe_codec.h"
#include "codec/mesh.h"
#include "codec/region_flood.h"
#include "codec/reuse_split.h"
#include "format/container.h"

namespace mc {

// A decoded frame and what later frames need of it.
struct DecodedFrame {
  Mesh mesh;
  // Persistent vertex ids: a reused vertex keeps the id it had in the reference frame, every
  // other vertex gets the next unused id of its group (a keyframe numbers its vertices 0..n-1).
  std::vector<uint32_t> vertex_ids;
  uint64_t next_id = 0;  // a decoder fails (kLimitExceeded) before an id would pass 2^32-1
  // For each vertex, the reference vertex it was moved from (kNoSource for new vertices).
  std::vector<uint32_t> source_vertex;
  static constexpr uint32_t kNoSource = UINT32_MAX;
  // The vertices that split reused triangles (format 1.8) are vertices first_split ..
  // first_split + split_corners.size() - 1; each lies between the corners listed (an edge
  // split's two, kNoSource in the third place), for tools that carry per-vertex data over to
  // them (mcdec's velocities).
  uint32_t first_split = 0;
  std::vector<std::array<uint32_t, 3>> split_corners;
};

// A keyframe's state: ids 0..n-1, no sources.
DecodedFrame keyframe_state(Mesh mesh);

enum class ResidualMode : uint8_t {
  kNone = 0,    // the rigid motion alone
  kNormal = 1,  // one value per vertex, along the rotated reference vertex normal
  kVector = 2,  // three values per vertex
};
inline constexpr uint8_t kResidualModeCount = 3;

// A patch's rigid motion, quantized: p' = R(q) p + t.
struct PatchMotion {
  std::array<int32_t, 3> rotation{};     // unit quaternion (x, y, z) x 2^kRotationBits, w >= 0
  std::array<int32_t, 3> translation{};  // in units of step / 2^kTranslationBits
  ResidualMode mode = ResidualMode::kNormal;
};
inline constexpr int kRotationBits = 20;
inline constexpr int kTranslationBits = 6;

// A remainder point whose weld value the weld rule gets wrong (format 1.3): its index in
// Draco's decoded order and its value (0: new, k: the (k-1)-th reused vertex).
struct WeldException {
  uint32_t point = 0, value = 0;
  bool operator==(const WeldException&) const = default;
};

struct PredictedFrame {
  // One label per reference triangle: 0 = not reused, k = reused by patch k - 1.
  std::vector<uint32_t> labels;
  std::vector<PatchMotion> patches;
  // Quantized residuals in units of the step, for the reused vertices in canonical order
  // (ascending reference vertex index), 0, 1 or 3 values each by their owner patch's mode.
  std::vector<int32_t> residuals;
  // Draco mesh of the remainder and the seam; empty when there is no remainder. With
  // weld_radius 0 it has one weld value per point (a GENERIC attribute: 0 a new vertex, k the
  // k-th reused vertex in canonical order); otherwise it is a plain mesh (positions only)
  // welded by position (format 1.3, weld_by_position()).
  std::vector<uint8_t> remainder;
  // 0: welds coded as the attribute. u in 1..kMaxWeldRadius: welds by position within
  // weld_radius(step, u) (payload Flags bit 1, format 1.3); needs a remainder.
  uint32_t weld_radius = 0;
  // With weld_radius > 0: the points whose value overrides the rule's, ascending by point.
  std::vector<WeldException> weld_exceptions;
  // The remainder leaves out the triangles that close the gaps between it and the reused
  // region; the decoder derives them by the fill rule (payload Flags bit 2, format 1.4,
  // codec/seam_fill.h). Valid with or without a remainder.
  bool derived_fill = false;
  // The strip (payload Flags bit 3, format 1.5, codec/seam_strip.h): remainder triangles coded
  // as references to the decoded frame's vertices instead of in the Draco remainder, and the
  // range-coded bytes that hold them. Valid with or without a remainder.
  uint32_t strip_triangles = 0;
  std::vector<uint8_t> strip;
  // Seeds whose flood over the reused triangles gives back `labels` (payload Flags bit 5,
  // format 1.7, codec/region_flood.h), ascending by triangle; empty when the labels do not go
  // by a flood. serialize_predicted_frame() codes the labels this way where it is smaller and
  // the flood gives back the labels exactly. A parsed payload has the seeds it was coded with.
  std::vector<RegionSeed> seeds;
  // Splits of the reused triangles, applied in order after the residuals place the reused
  // vertices (payload Flags bit 6, format 1.8, codec/reuse_split.h); each adds a vertex after
  // the reused ones (before the remainder's) and two triangles after the reused ones. A welded
  // remainder point may name a split vertex as it names a reused one (its canonical index
  // continues the reused vertices'), though an encoder has no reason to.
  std::vector<ReuseSplit> splits;
};

// The geometry both sides derive from the reference and the labels.
struct ReuseLayout {
  std::vector<uint32_t> vertices;  // reused reference vertices, ascending (canonical order)
  std::vector<uint32_t> owner;     // per reused vertex: its patch (smallest incident label - 1)
  std::vector<uint32_t> slot;      // per reference vertex: canonical index, or UINT32_MAX
};
ReuseLayout reuse_layout(const Mesh& reference, std::span<const uint32_t> labels);

// The residual quantization step of a reference frame: its bounding box's longest side over
// 2^qp - 1 (Draco's position step for the same qp). Positive for a non-empty reference.
double residual_step(const Mesh& reference, int quantization_bits);

// Area-weighted unit vertex normals of the reference, in double (zero for unused vertices).
std::vector<std::array<double, 3>> reference_normals(const Mesh& reference);

// The dequantized motion: row-major rotation and translation.
struct RigidMotion {
  std::array<double, 9> rotation{1, 0, 0, 0, 1, 0, 0, 0, 1};
  std::array<double, 3> translation{};
  std::array<double, 3> apply(const std::array<double, 3>& p) const;
  std::array<double, 3> rotate(const std::array<double, 3>& v) const;
};
RigidMotion dequantize_motion(const PatchMotion& motion, double step);
// Quantizes a rotation (row-major, orthonormal) and translation; kInvalidArgument when the
// translation does not fit.
StatusOr<PatchMotion> quantize_motion(const std::array<double, 9>& rotation,
                                      const std::array<double, 3>& translation, double step,
                                      ResidualMode mode);

int residual_count(ResidualMode mode);

// How a payload codes its residual deltas (its Flags byte).
enum class ResidualCoding : uint8_t {
  kZstdVarints,  // format 1.1: ZigZag varints compressed by zstd (flags 0)
  kRange,        // format 1.2: adaptive binary range coding with contexts (flag bit 0)
};
// The first format minor version with range-coded residuals.
inline constexpr uint16_t kMinorRangeCodedResiduals = 2;
// The first format minor version with remainders welded by position.
inline constexpr uint16_t kMinorPositionWelds = 3;
// The first format minor version whose decoders derive the seam fill (codec/seam_fill.h).
inline constexpr uint16_t kMinorDerivedFill = 4;
// The first format minor version with a coded strip (codec/seam_strip.h).
inline constexpr uint16_t kMinorCodedStrip = 5;
// The first format minor version with labels coded by their neighbours (codec/label_coder.h).
inline constexpr uint16_t kMinorContextLabels = 6;
// The first format minor version with labels by a flood from seeds (codec/region_flood.h).
inline constexpr uint16_t kMinorFloodLabels = 7;
// The first format minor version with splits of reused triangles (codec/reuse_split.h).
inline constexpr uint16_t kMinorReuseSplits = 8;
// A payload holds at most as many splits as it reuses triangles, and at most this many per
// byte of its Splits field (plus as many): what a decoder allocates stays proportional to
// the reference and to the payload.
inline constexpr uint64_t kSplitsPerByte = 16;

// The oldest format minor version whose decoders read `payload` (a serialized predicted
// frame): 8 when it splits reused triangles, else 7 when its labels go by a flood from seeds, else
// 6 when they are coded by their neighbours, else 5 when it has a coded strip, else 4 when its seam
// fill is derived, else 3 when its remainder is welded by position, else 2 when its residuals are
// range-coded, else 1. The encoder passes it to the container writer, which stamps the stream with
// the newest minor its frames need.
uint16_t predicted_payload_minor(std::span<const uint8_t> payload);

// The rule for a payload's Flags byte (spec/FORMAT.md, "Flags") as a decoder of format
// 1.`decoder_minor` applies it in a stream of minor `stream_minor`: a bit the decoder does not
// know is kUnsupportedVersion in a newer stream and kCorruptStream otherwise; a known bit in a
// stream older than the bit is kCorruptStream. parse_predicted_frame() applies it as this
// decoder (fmt::kFormatMinor); tests play older decoders with it.
Status check_payload_flags(uint8_t flags, uint16_t stream_minor,
                           uint16_t decoder_minor = fmt::kFormatMinor);

// Welds by position (format 1.3, spec/FORMAT.md "Weld rule"). The radius is coded as an
// integer u in units of step / 2^kWeldRadiusBits (step: residual_step()), 1 <= u <=
// kMaxWeldRadius (256 steps); the search compares at most kWeldWorkFactor x (points +
// candidates) pairs and fails with kLimitExceeded beyond, however the points are placed.
inline constexpr int kWeldRadiusBits = 8;
inline constexpr uint32_t kMaxWeldRadius = 65535;
inline constexpr uint64_t kWeldWorkFactor = 64;
double weld_radius(double step, uint32_t units);  // (units x step) / 2^kWeldRadiusBits

// The reused vertices a remainder point may weld to: those on an edge that exactly one
// triangle of the reused region (canonical corners) has, ascending.
std::vector<uint32_t> weld_candidates(std::span<const Triangle> reused_triangles,
                                      size_t reused_vertices);

// The weld rule: for each point, 0 (a new vertex) or k (welded to canonical reused vertex
// k - 1: the candidate nearest to it within `radius`, the smallest index among equally near
// ones). `reused` is the reused region as decoded (canonical positions and triangles). Several
// points may weld to one vertex. kCorruptStream for a point that is not finite,
// kLimitExceeded over the work cap. The exceptions are applied after the search: kCorruptStream
// for a point past the points or a value past the reused vertices.
StatusOr<std::vector<uint32_t>> weld_by_position(const Mesh& reused, std::span<const Vec3f> points,
                                                 double radius,
                                                 std::span<const WeldException> exceptions = {});

// The encoder's remainder: `mesh` with its welded vertices at the decoded positions of their
// reused vertices, `weld` their values as the weld attribute's (0: new). Coded by position
// (weld_radius > 0, with the exceptions the rule needs at the radius that needs the fewest)
// when that gives back exactly the attribute form's welded triangles and new vertices and is
// smaller; otherwise with the weld attribute (weld_radius 0), so that no frame is larger than
// before 1.3.
struct WeldedRemainder {
  std::vector<uint8_t> bytes;                  // PredictedFrame::remainder
  uint32_t weld_radius = 0;                    // PredictedFrame::weld_radius
  std::vector<WeldException> weld_exceptions;  // PredictedFrame::weld_exceptions
};
StatusOr<WeldedRemainder> encode_welded_remainder(const Mesh& mesh, std::span<const uint32_t> weld,
                                                  const Mesh& reused, double step,
                                                  const KeyframeSettings& settings);

// A remainder as the decoding process outputs it, for an encoder that codes a strip against
// it: the positions of its new vertices (output indices reused + i, in Draco's decoded order)
// and its triangles with output corners. `reused` is the reused region as decoded (canonical
// positions and triangles); `coded` holds the remainder's fields (remainder, weld radius and
// exceptions).
struct OutputRemainder {
  std::vector<Vec3f> new_positions;
  std::vector<Triangle> triangles;
  std::vector<uint64_t> reused_boundary;  // the reused region's boundary edges, as the strip's
};
StatusOr<OutputRemainder> output_remainder(const PredictedFrame& coded, const Mesh& reused,
                                           double step, uint64_t max_elements);

// Payload bytes <-> PredictedFrame. The residual stream is predicted from already decoded
// neighbours, so both need the reference. parse_predicted_frame() treats the bytes as
// untrusted: every count is checked against the reference and `max_elements` before it
// allocates; failures are kCorruptStream or kLimitExceeded, and kUnsupportedVersion for a flag
// of a newer minor version. `format_minor` is the stream's minor version (the container's
// format_minor()): a flag bit in a stream older than the minor that gave it meaning (range-coded
// residuals before 1.2, position welds before 1.3, ...) is corrupt. The labels are written as
// runs, or (with range-coded residuals) coded by their neighbours where that saves enough.
enum class LabelCoding : uint8_t {
  kRuns,      // zstd-compressed (label, run) pairs: format 1.1
  kSmallest,  // with kRange residuals, the neighbour coding (format 1.6, Flags bit 4) where it
              // saves a byte per 32 reference triangles or more (its decoding time), else the
              // runs; and the flood from the frame's seeds (format 1.7, Flags bit 5) where that
              // gives back the labels and is smaller than the form otherwise taken
};
StatusOr<std::vector<uint8_t>> serialize_predicted_frame(
    const PredictedFrame& frame, const Mesh& reference,
    ResidualCoding coding = ResidualCoding::kRange, LabelCoding labels = LabelCoding::kSmallest);
StatusOr<PredictedFrame> parse_predicted_frame(std::span<const uint8_t> payload,
                                               const Mesh& reference, uint64_t max_elements,
                                               uint16_t format_minor = fmt::kFormatMinor);

// Where a payload's residual section lies, for tools and tests that measure or replace it: its
// size varint starts at `start`, its bytes are [begin, end). Walks the syntax only (no
// reference needed, nothing decompressed); kCorruptStream when the payload ends early.
struct ResidualSectionSpan {
  size_t start = 0, begin = 0, end = 0;
};
StatusOr<ResidualSectionSpan> locate_residual_section(std::span<const uint8_t> payload);

// The decoding process: the new frame from the reference and a parsed payload.
StatusOr<DecodedFrame> reconstruct_predicted(const DecodedFrame& reference,
                                             const PredictedFrame& frame, int quantization_bits,
                                             uint64_t max_elements);

// The payload's residual prediction (the rounded mean of the earlier same-owner neighbours,
// "Decoding process"), for an encoder that chooses residuals knowing what the decoder will
// predict: a residual equal to its prediction is the cheapest to code.
class ResidualPrediction {
 public:
  ResidualPrediction(const Mesh& reference, std::span<const uint32_t> labels,
                     std::span<const PatchMotion> patches);
  // The prediction of component `c` of canonical vertex `i`, from the residuals (laid out as
  // PredictedFrame::residuals) of the vertices before i.
  int64_t predict(std::span<const int32_t> residuals, uint32_t i, int c) const;
  uint32_t first(uint32_t i) const { return first_[i]; }  // index of i's first residual
  uint8_t count(uint32_t i) const { return count_[i]; }

 private:
  ReuseLayout layout_;
  std::vector<uint32_t> offsets_, items_, first_;
  std::vector<uint8_t> count_;
};

// Parse + reconstruct.
StatusOr<DecodedFrame> decode_predicted_frame(std::span<const uint8_t> payload,
                                              const DecodedFrame& reference,
                                              int quantization_bits, uint64_t max_elements,
                                              uint16_t format_minor = fmt::kFormatMinor);

}  // namespace mc
