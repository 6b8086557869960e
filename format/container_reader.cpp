// ContainerReader: opens a .mcs 1.x stream (spec/FORMAT.md, "Decoding"); 1.1 adds predicted
// frames, which are valid only in a stream that says 1.1 or newer. Reads the file
// header, the footer, the sequence header and the frame index, then walks every chunk that
// lies between indexed frames (metadata, skippable chunks), so that each byte of the stream is
// accounted for. Every size read from the stream is checked against the bytes present and the
// Limits before anything is allocated for it.
#include <cmath>

#include "format/bytes.h"
#include "format/container.h"
#include "format/container_shared.h"
#include "format/crc32c.h"

namespace mc::fmt {
namespace {

using namespace layout;

std::string at(uint64_t offset) { return "offset " + std::to_string(offset) + ": "; }

// The start of a chunk: its type, the size of its body and where the body begins.
struct ChunkPrefix {
  uint8_t type = 0;
  uint64_t body_size = 0;
  uint64_t prefix_size = 0;  // type byte + size varint
  uint64_t chunk_size() const { return prefix_size + body_size + kChunkCrcSize; }
};

// Decodes a chunk prefix from the first bytes of a chunk starting at `offset`.
StatusOr<ChunkPrefix> parse_prefix(std::span<const uint8_t> bytes, uint64_t offset) {
  ByteReader r(bytes, offset);
  ChunkPrefix p;
  MC_ASSIGN_OR_RETURN(p.type, r.read_u8());
  MC_ASSIGN_OR_RETURN(p.body_size, r.read_varint());
  p.prefix_size = r.position();
  if (p.body_size > UINT64_MAX - 64) return corrupt_stream(at(offset) + "chunk size overflows");
  return p;
}

Status check_crc(std::span<const uint8_t> chunk, uint64_t offset, uint8_t type, bool verify) {
  if (!verify) return Status();
  const size_t covered = chunk.size() - kChunkCrcSize;
  const uint32_t stored = load_le32(chunk.data() + covered);
  const uint32_t computed = crc32c(chunk.data(), covered);
  if (stored == computed) return Status();
  return corrupt_stream(at(offset) + "chunk " + chunk_type_name(type) + " CRC mismatch");
}

// A field value outside its allowed range.
Status bad_field(uint64_t offset, const std::string& what) {
  return corrupt_stream(at(offset) + "sequence header: " + what);
}

StatusOr<std::string> read_string(ByteReader& r, size_t max_bytes, const char* name) {
  const uint64_t start = r.stream_offset();
  MC_ASSIGN_OR_RETURN(const uint64_t n, r.read_varint());
  if (n > max_bytes)
    return bad_field(start, std::string(name) + " is " + std::to_string(n) +
                                " bytes, at most " + std::to_string(max_bytes) + " allowed");
  MC_ASSIGN_OR_RETURN(auto bytes, r.read_bytes(n));
  if (!is_valid_utf8(bytes)) return bad_field(start, std::string(name) + " is not UTF-8");
  return std::string(bytes.begin(), bytes.end());
}

Status check_bbox(const SequenceHeader& h, uint64_t offset) {
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(h.bbox_min[i]) || !std::isfinite(h.bbox_max[i]))
      return bad_field(offset, "bounding box is not finite");
    if (h.frame_count > 0 && h.bbox_min[i] > h.bbox_max[i])
      return bad_field(offset, "bounding box min above max");
  }
  return Status();
}

Status read_vec3(ByteReader& r, std::array<float, 3>& v) {
  for (float& x : v) {
    MC_ASSIGN_OR_RETURN(x, r.read_f32());
  }
  return Status();
}

StatusOr<SequenceHeader> parse_sequence_header(ByteReader& r, bool allow_trailing) {
  const uint64_t start = r.stream_offset();
  SequenceHeader h;
  MC_ASSIGN_OR_RETURN(h.frame_count, r.read_u32());
  MC_ASSIGN_OR_RETURN(h.frame_rate_num, r.read_u32());
  MC_ASSIGN_OR_RETURN(h.frame_rate_den, r.read_u32());
  MC_RETURN_IF_ERROR(read_vec3(r, h.bbox_min));
  MC_RETURN_IF_ERROR(read_vec3(r, h.bbox_max));
  MC_ASSIGN_OR_RETURN(h.quantization_bits, r.read_u8());
  MC_ASSIGN_OR_RETURN(h.compression_level, r.read_u8());
  MC_ASSIGN_OR_RETURN(h.gop, r.read_u32());
  MC_ASSIGN_OR_RETURN(h.encoder, read_string(r, kMaxEncoderBytes, "encoder"));
  MC_ASSIGN_OR_RETURN(h.settings, read_string(r, kMaxSettingsBytes, "settings"));
  if (h.frame_rate_den == 0) return bad_field(start, "frame_rate_den is 0");
  if (h.quantization_bits > kMaxQuantizationBits)
    return bad_field(start, "quantization_bits " + std::to_string(h.quantization_bits) +
                                " above " + std::to_string(kMaxQuantizationBits));
  if (h.compression_level > kMaxCompressionLevel)
    return bad_field(start, "compression_level " + std::to_string(h.compression_level) +
                                " above " + std::to_string(kMaxCompressionLevel));
  MC_RETURN_IF_ERROR(check_bbox(h, start));
  if (!r.at_end() && !allow_trailing)
    return bad_field(r.stream_offset(), std::to_string(r.remaining()) +
                                            " bytes after the last field (format 1.0)");
  return h;
}

// Frame index entry fields as stored.
struct IndexEntry {
  uint8_t type = 0;
  uint32_t reference_distance = 0, vertex_count = 0, triangle_count = 0;
  uint64_t gap = 0, size = 0;
};

StatusOr<IndexEntry> parse_index_entry(ByteReader& r) {
  IndexEntry e;
  MC_ASSIGN_OR_RETURN(e.type, r.read_u8());
  MC_ASSIGN_OR_RETURN(e.reference_distance, r.read_varint32());
  MC_ASSIGN_OR_RETURN(e.vertex_count, r.read_varint32());
  MC_ASSIGN_OR_RETURN(e.triangle_count, r.read_varint32());
  MC_ASSIGN_OR_RETURN(e.gap, r.read_varint());
  MC_ASSIGN_OR_RETURN(e.size, r.read_varint());
  return e;
}

}  // namespace

// The steps of ContainerReader::open(), sharing the source, its size and the reader built.
class ContainerReader::Opener {
 public:
  Opener(ContainerReader& out, const Limits& limits)
      : out_(out), limits_(limits), size_(out.source_->size()) {}

  Status run();

 private:
  StatusOr<std::vector<uint8_t>> read(uint64_t offset, uint64_t n, const char* what);
  StatusOr<ChunkPrefix> read_prefix(uint64_t offset, uint64_t end);
  StatusOr<std::vector<uint8_t>> read_chunk(uint64_t offset, const ChunkPrefix& p);
  Status read_file_header();
  Status read_footer();
  Status read_sequence_header();
  Status read_index();
  Status check_entry_type(const IndexEntry& e, uint32_t index, const std::string& where) const;
  Status add_entry(const IndexEntry& e, uint32_t index, uint64_t entry_offset,
                   uint64_t& cursor);
  Status walk(uint64_t begin, uint64_t end);
  Status check_skipped_crc(uint64_t offset, const ChunkPrefix& p);
  Status read_metadata(uint64_t offset, const ChunkPrefix& p);
  void build_keyframe_table();

  ContainerReader& out_;
  const Limits& limits_;
  const uint64_t size_;
  uint64_t index_offset_ = 0;
  uint64_t frames_start_ = 0;
};

StatusOr<std::vector<uint8_t>> ContainerReader::Opener::read(uint64_t offset, uint64_t n,
                                                             const char* what) {
  if (offset > size_ || n > size_ - offset)
    return corrupt_stream(at(offset) + "truncated " + what + " (needs " + std::to_string(n) +
                          " bytes, stream is " + std::to_string(size_) + " bytes)");
  std::vector<uint8_t> bytes(static_cast<size_t>(n));
  MC_RETURN_IF_ERROR(out_.source_->read_at(offset, bytes.data(), bytes.size()));
  return bytes;
}

// Reads the prefix of the chunk at `offset`, which must end by `end`.
StatusOr<ChunkPrefix> ContainerReader::Opener::read_prefix(uint64_t offset, uint64_t end) {
  const uint64_t n = std::min<uint64_t>(kMaxChunkPrefix, end - offset);
  MC_ASSIGN_OR_RETURN(auto bytes, read(offset, n, "chunk header"));
  MC_ASSIGN_OR_RETURN(ChunkPrefix p, parse_prefix(bytes, offset));
  if (p.chunk_size() > end - offset)
    return corrupt_stream(at(offset) + "chunk " + chunk_type_name(p.type) + " of " +
                          std::to_string(p.chunk_size()) + " bytes runs past offset " +
                          std::to_string(end));
  return p;
}

StatusOr<std::vector<uint8_t>> ContainerReader::Opener::read_chunk(uint64_t offset,
                                                                   const ChunkPrefix& p) {
  MC_ASSIGN_OR_RETURN(auto chunk, read(offset, p.chunk_size(), "chunk"));
  MC_RETURN_IF_ERROR(check_crc(chunk, offset, p.type, limits_.verify_checksums));
  return chunk;
}

Status ContainerReader::Opener::read_file_header() {
  if (size_ < kFileHeaderSize)
    return corrupt_stream("stream of " + std::to_string(size_) +
                          " bytes is shorter than the 16-byte file header");
  MC_ASSIGN_OR_RETURN(auto h, read(0, kFileHeaderSize, "file header"));
  if (!std::equal(kFileMagic.begin(), kFileMagic.end(), h.begin()))
    return corrupt_stream("offset 0: not a .mcs stream (bad magic)");
  const uint16_t major = load_le16(&h[4]);
  const uint16_t minor = load_le16(&h[6]);
  if (major != kFormatMajor)
    return unsupported_version("format " + std::to_string(major) + "." +
                               std::to_string(minor) + " (this decoder reads " +
                               std::to_string(kFormatMajor) + ".x)");
  if (limits_.verify_checksums && crc32c(h.data(), 12) != load_le32(&h[12]))
    return corrupt_stream("offset 12: file header CRC mismatch");
  const uint32_t flags = load_le32(&h[8]);
  if (flags != 0)
    return corrupt_stream("offset 8: reserved file header flags set (" +
                          std::to_string(flags) + ")");
  out_.format_minor_ = minor;
  return Status();
}

Status ContainerReader::Opener::read_footer() {
  const uint64_t min_size = kFileHeaderSize + 2 * kMinChunkSize + kFooterSize;
  if (size_ < min_size)
    return corrupt_stream("stream of " + std::to_string(size_) + " bytes is too short for " +
                          "a header, two chunks and a footer (" + std::to_string(min_size) +
                          ")");
  const uint64_t footer = size_ - kFooterSize;
  MC_ASSIGN_OR_RETURN(auto f, read(footer, kFooterSize, "footer"));
  if (!std::equal(kFooterMagic.begin(), kFooterMagic.end(), f.begin() + 8))
    return corrupt_stream(at(footer + 8) + "bad footer magic (truncated stream?)");
  if (limits_.verify_checksums && crc32c(f.data(), 12) != load_le32(&f[12]))
    return corrupt_stream(at(footer + 12) + "footer CRC mismatch");
  index_offset_ = load_le64(f.data());
  if (index_offset_ < kFileHeaderSize + kMinChunkSize ||
      index_offset_ > footer - kMinChunkSize)
    return corrupt_stream(at(footer) + "frame index offset " + std::to_string(index_offset_) +
                          " outside the stream");
  return Status();
}

Status ContainerReader::Opener::read_sequence_header() {
  const uint64_t offset = kFileHeaderSize;
  MC_ASSIGN_OR_RETURN(ChunkPrefix p, read_prefix(offset, index_offset_));
  if (p.type != kChunkSequenceHeader)
    return corrupt_stream(at(offset) + "expected the sequence header chunk, found " +
                          chunk_type_name(p.type));
  if (p.body_size > kMaxSequenceHeaderBody)
    return corrupt_stream(at(offset) + "sequence header of " + std::to_string(p.body_size) +
                          " bytes exceeds 1 MiB");
  MC_ASSIGN_OR_RETURN(auto chunk, read_chunk(offset, p));
  ByteReader r(std::span<const uint8_t>(chunk).subspan(p.prefix_size, p.body_size),
               offset + p.prefix_size);
  MC_ASSIGN_OR_RETURN(out_.header_, parse_sequence_header(r, out_.format_minor_ > kFormatMinor));
  if (out_.header_.frame_count > limits_.max_frames)
    return limit_exceeded(at(offset) + std::to_string(out_.header_.frame_count) +
                          " frames, limit " + std::to_string(limits_.max_frames));
  frames_start_ = offset + p.chunk_size();
  return Status();
}

// Frame type and reference distance of an index entry: a keyframe references itself
// (distance 0); a predicted frame (format 1.1 and newer) the frame before it (distance 1) and
// is never the first frame.
Status ContainerReader::Opener::check_entry_type(const IndexEntry& e, uint32_t index,
                                                 const std::string& where) const {
  if (e.type > uint8_t(FrameType::kPredicted))
    return corrupt_stream(where + ": reserved frame type " + std::to_string(e.type));
  if (e.type == uint8_t(FrameType::kKeyframe)) {
    if (e.reference_distance != 0)
      return corrupt_stream(where + ": a keyframe must reference itself (distance 0, found " +
                            std::to_string(e.reference_distance) + ")");
    return Status();
  }
  if (out_.format_minor_ < kMinorPredictedFrames)
    return unsupported_version(where + ": a predicted frame in a format 1." +
                               std::to_string(out_.format_minor_) +
                               " stream (predicted frames need format 1.1)");
  if (index == 0)
    return corrupt_stream(where + ": the first frame is predicted; it must be a keyframe");
  if (e.reference_distance != 1)
    return corrupt_stream(where + ": a predicted frame must reference the frame before it " +
                          "(distance 1, found " + std::to_string(e.reference_distance) + ")");
  return Status();
}

Status ContainerReader::Opener::add_entry(const IndexEntry& e, uint32_t index,
                                          uint64_t entry_offset, uint64_t& cursor) {
  const std::string where = at(entry_offset) + "frame index entry " + std::to_string(index);
  MC_RETURN_IF_ERROR(check_entry_type(e, index, where));
  if (e.vertex_count > limits_.max_elements || e.triangle_count > limits_.max_elements)
    return limit_exceeded(where + ": more than " + std::to_string(limits_.max_elements) +
                          " vertices or triangles");
  if (e.size > limits_.max_frame_bytes)
    return limit_exceeded(where + ": chunk of " + std::to_string(e.size) + " bytes, limit " +
                          std::to_string(limits_.max_frame_bytes));
  if (e.gap > index_offset_ - cursor || e.size > index_offset_ - cursor - e.gap)
    return corrupt_stream(where + ": chunk runs past the frame index");
  if (e.size < kMinFrameChunkSize)
    return corrupt_stream(where + ": chunk of " + std::to_string(e.size) +
                          " bytes is too small");
  MC_RETURN_IF_ERROR(walk(cursor, cursor + e.gap));
  FrameInfo info{index,          FrameType(e.type), index - e.reference_distance,
                 e.vertex_count, e.triangle_count, cursor + e.gap, e.size};
  out_.frames_.push_back(info);
  cursor = info.offset + info.size;
  return Status();
}

Status ContainerReader::Opener::read_index() {
  MC_ASSIGN_OR_RETURN(ChunkPrefix p, read_prefix(index_offset_, size_ - kFooterSize));
  if (p.type != kChunkFrameIndex)
    return corrupt_stream(at(index_offset_) + "expected the frame index chunk, found " +
                          chunk_type_name(p.type));
  if (p.chunk_size() != size_ - kFooterSize - index_offset_)
    return corrupt_stream(at(index_offset_) + "frame index does not end at the footer");
  const uint32_t count = out_.header_.frame_count;
  if (p.body_size > kMaxVarint32Bytes + uint64_t(count) * kMaxIndexEntrySize)
    return corrupt_stream(at(index_offset_) + "frame index of " + std::to_string(p.body_size) +
                          " bytes is too large for " + std::to_string(count) + " frames");
  MC_ASSIGN_OR_RETURN(auto chunk, read_chunk(index_offset_, p));
  ByteReader r(std::span<const uint8_t>(chunk).subspan(p.prefix_size, p.body_size),
               index_offset_ + p.prefix_size);
  MC_ASSIGN_OR_RETURN(const uint32_t listed, r.read_varint32());
  if (listed != count)
    return corrupt_stream(at(index_offset_) + "frame index lists " + std::to_string(listed) +
                          " frames, the sequence header " + std::to_string(count));
  if (uint64_t(count) * kMinIndexEntrySize > r.remaining())
    return corrupt_stream(at(index_offset_) + "frame index too short for " +
                          std::to_string(count) + " frames");
  out_.frames_.reserve(count);  // bounded by the index bytes just checked
  uint64_t cursor = frames_start_;
  for (uint32_t i = 0; i < count; ++i) {
    const uint64_t entry_offset = r.stream_offset();
    MC_ASSIGN_OR_RETURN(const IndexEntry e, parse_index_entry(r));
    MC_RETURN_IF_ERROR(add_entry(e, i, entry_offset, cursor));
  }
  if (!r.at_end() && out_.format_minor_ <= kFormatMinor)
    return corrupt_stream(at(r.stream_offset()) + std::to_string(r.remaining()) +
                          " bytes after the last frame index entry");
  return walk(cursor, index_offset_);
}

// Walks the chunks that fill [begin, end): metadata and skippable chunks only.
Status ContainerReader::Opener::walk(uint64_t begin, uint64_t end) {
  uint64_t offset = begin;
  while (offset < end) {
    MC_ASSIGN_OR_RETURN(ChunkPrefix p, read_prefix(offset, end));
    if (p.type == kChunkMetadata) {
      MC_RETURN_IF_ERROR(read_metadata(offset, p));
    } else if (p.type == kChunkKeyframe || p.type == kChunkPredictedFrame ||
               p.type == kChunkSequenceHeader || p.type == kChunkFrameIndex) {
      return corrupt_stream(at(offset) + "chunk " + chunk_type_name(p.type) +
                            " is not allowed here (not in the frame index)");
    } else if (!is_skippable_chunk(p.type)) {
      return unsupported_version(at(offset) + "unknown chunk " +
                                 chunk_type_name(p.type) + " (this decoder reads format " +
                                 std::to_string(kFormatMajor) + "." +
                                 std::to_string(kFormatMinor) + ")");
    } else if (limits_.verify_checksums) {
      MC_RETURN_IF_ERROR(check_skipped_crc(offset, p));
    }
    offset += p.chunk_size();
  }
  return Status();
}

// Checks the CRC of a chunk that is skipped, in blocks, so that a bit flip turning a known
// chunk's type into a skippable one is still caught, without allocating the chunk.
Status ContainerReader::Opener::check_skipped_crc(uint64_t offset, const ChunkPrefix& p) {
  constexpr size_t kBlock = 64 * 1024;
  std::vector<uint8_t> block(std::min<uint64_t>(kBlock, p.chunk_size()));
  const uint64_t covered = p.chunk_size() - kChunkCrcSize;
  uint32_t crc = 0;
  for (uint64_t done = 0; done < covered;) {
    const size_t n = size_t(std::min<uint64_t>(block.size(), covered - done));
    MC_RETURN_IF_ERROR(out_.source_->read_at(offset + done, block.data(), n));
    crc = crc32c(block.data(), n, crc);
    done += n;
  }
  uint8_t stored[kChunkCrcSize];
  MC_RETURN_IF_ERROR(out_.source_->read_at(offset + covered, stored, kChunkCrcSize));
  if (load_le32(stored) == crc) return Status();
  return corrupt_stream(at(offset) + "chunk " + chunk_type_name(p.type) + " CRC mismatch");
}

Status ContainerReader::Opener::read_metadata(uint64_t offset, const ChunkPrefix& p) {
  if (out_.metadata_) return corrupt_stream(at(offset) + "second metadata chunk");
  if (p.body_size > limits_.max_metadata_bytes)
    return limit_exceeded(at(offset) + "metadata of " + std::to_string(p.body_size) +
                          " bytes, limit " + std::to_string(limits_.max_metadata_bytes));
  MC_ASSIGN_OR_RETURN(auto chunk, read_chunk(offset, p));
  auto text = std::span<const uint8_t>(chunk).subspan(p.prefix_size, p.body_size);
  if (!is_valid_utf8(text)) return corrupt_stream(at(offset) + "metadata is not UTF-8");
  out_.metadata_ = std::string(text.begin(), text.end());
  return Status();
}

void ContainerReader::Opener::build_keyframe_table() {
  out_.keyframe_before_.resize(out_.frames_.size());
  uint32_t last = 0;
  for (const FrameInfo& f : out_.frames_) {
    if (f.type == FrameType::kKeyframe) last = f.index;
    out_.keyframe_before_[f.index] = last;
  }
}

Status ContainerReader::Opener::run() {
  MC_RETURN_IF_ERROR(read_file_header());
  MC_RETURN_IF_ERROR(read_footer());
  MC_RETURN_IF_ERROR(read_sequence_header());
  MC_RETURN_IF_ERROR(read_index());
  build_keyframe_table();
  return Status();
}

StatusOr<ContainerReader> ContainerReader::open(std::unique_ptr<ByteSource> source,
                                                const Limits& limits) {
  if (!source) return invalid_argument("ContainerReader::open: no source");
  ContainerReader reader;
  reader.source_ = std::move(source);
  reader.limits_ = limits;
  MC_RETURN_IF_ERROR(Opener(reader, limits).run());
  return reader;
}

StatusOr<ContainerReader> ContainerReader::open_file(const std::string& path,
                                                     const Limits& limits) {
  MC_ASSIGN_OR_RETURN(std::unique_ptr<FileSource> source, FileSource::open(path));
  StatusOr<ContainerReader> reader = open(std::move(source), limits);
  if (!reader.ok()) return reader.status().with_context(path);
  return reader;
}

StatusOr<std::vector<uint8_t>> ContainerReader::read_frame(uint32_t index) {
  if (index >= frames_.size())
    return invalid_argument("frame " + std::to_string(index) + " out of range (" +
                            std::to_string(frames_.size()) + " frames)");
  const FrameInfo& f = frames_[index];
  const std::string where = at(f.offset) + "frame " + std::to_string(index) + ": ";
  std::vector<uint8_t> chunk(static_cast<size_t>(f.size));  // f.size was checked against the stream
  MC_RETURN_IF_ERROR(source_->read_at(f.offset, chunk.data(), chunk.size()));
  MC_ASSIGN_OR_RETURN(ChunkPrefix p, parse_prefix(chunk, f.offset));
  const uint8_t expected =
      f.type == FrameType::kKeyframe ? kChunkKeyframe : kChunkPredictedFrame;
  if (p.type != expected)
    return corrupt_stream(where + "the index says " + chunk_type_name(expected) +
                          ", the chunk is " + chunk_type_name(p.type));
  if (p.chunk_size() != f.size)
    return corrupt_stream(where + "chunk is " + std::to_string(p.chunk_size()) +
                          " bytes, the index says " + std::to_string(f.size));
  MC_RETURN_IF_ERROR(check_crc(chunk, f.offset, p.type, limits_.verify_checksums));
  ByteReader r(std::span<const uint8_t>(chunk).subspan(p.prefix_size, p.body_size),
               f.offset + p.prefix_size);
  MC_ASSIGN_OR_RETURN(const uint32_t number, r.read_varint32());
  MC_ASSIGN_OR_RETURN(const uint32_t distance, r.read_varint32());
  MC_ASSIGN_OR_RETURN(const uint32_t vertices, r.read_varint32());
  MC_ASSIGN_OR_RETURN(const uint32_t triangles, r.read_varint32());
  if (number != index || distance != index - f.reference || vertices != f.vertex_count ||
      triangles != f.triangle_count)
    return corrupt_stream(where + "chunk header disagrees with the frame index");
  const size_t payload_start = size_t(p.prefix_size) + r.position();
  const size_t payload_size = r.remaining();
  chunk.erase(chunk.begin(), chunk.begin() + std::ptrdiff_t(payload_start));
  chunk.resize(payload_size);
  return chunk;
}

uint32_t ContainerReader::keyframe_at_or_before(uint32_t index) const {
  if (keyframe_before_.empty()) return 0;
  if (index >= keyframe_before_.size()) index = uint32_t(keyframe_before_.size() - 1);
  return keyframe_before_[index];
}

}  // namespace mc::fmt
