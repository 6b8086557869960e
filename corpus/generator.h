// The corpus generator behind `mccorpus`: deterministic sequences of closed triangle meshes,
// each frame an independent iso-surface extraction of its kind's implicit field (fields.h,
// extract.h), so vertex counts and connectivity differ from frame to frame. Frames are
// written as frame_0000.obj (or .ply), ...; rigid kinds also write transforms.json.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "base/status.h"
#include "codec/mesh.h"
#include "corpus/fields.h"

namespace mc::corpus {

enum class FileFormat { kObj, kPly };

struct GeneratorOptions {
  Kind kind = Kind::kBlobs;
  uint32_t frames = 30;
  uint32_t resolution = 48;  // voxels per axis across [-1, 1]^3
  uint64_t seed = 1;
  FileFormat format = FileFormat::kObj;
};

inline constexpr uint32_t kMaxFrames = 10000;

struct GeneratedFrame {
  Mesh mesh;
  std::optional<RigidTransform> transform;  // rigid and cube only
};

// Frame `frame` of the sequence. Positions are rounded to 6 significant digits, exactly what
// the OBJ writer stores, so a frame read back from either format equals this mesh.
StatusOr<GeneratedFrame> generate_frame(const GeneratorOptions& options, uint32_t frame);

// "frame_0007.obj"
std::string frame_file_name(uint32_t frame, FileFormat format);

// Compact OBJ text ("v x y z" with 6 significant digits, "f a b c" 1-based) and binary
// little-endian PLY: the same bytes on every machine for the same mesh.
std::string obj_text(const Mesh& mesh);
std::vector<uint8_t> ply_bytes(const Mesh& mesh);

// transforms.json: per frame, rotation (3x3 row-major) and translation with
// p_frame = R p_ref + t; the reference is frame 0 (identity).
std::string transforms_json(const std::vector<RigidTransform>& transforms);

// Generates every frame and writes it into `out_dir` (created when missing), with
// transforms.json for rigid kinds and sequence.json (kind, seed, resolution, frames).
Status write_sequence(const GeneratorOptions& options, const std::string& out_dir);

}  // namespace mc::corpus
