// Mesh I/O for the frames of animation caches: readers for OBJ, PLY (ascii and binary), STL
// (ascii and binary) and glTF/GLB (including KHR_draco_mesh_compression), and writers for OBJ,
// binary little-endian PLY and GLB. Every reader treats its input as untrusted: counts are
// checked against the bytes available before anything is allocated, malformed input is
// kBadInput naming the file and the line (text formats) or element (binary formats), and
// non-finite coordinates are rejected. Every writer writes atomically (format/file_io.h).
//
// Implementation: obj_io.cpp, ply_io.cpp, stl_io.cpp, gltf_io.cpp (reader), glb_writer.cpp,
// mesh_io.cpp (dispatch by extension and magic).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "base/status.h"
#include "codec/mesh.h"

namespace mc {

// What a reader did besides reading: the attributes it dropped (format v1 codes positions and
// triangles only), the polygons it split, the statements it did not understand.
struct ReadReport {
  uint64_t polygons_triangulated = 0;  // n-gons (n > 3) fan-triangulated
  uint64_t dropped_normals = 0;        // normal values read and dropped
  uint64_t dropped_texcoords = 0;      // texture coordinate values read and dropped
  uint64_t dropped_colors = 0;         // per-vertex colours read and dropped
  uint64_t skipped_lines = 0;          // unknown OBJ statements, point/line elements, etc.
  std::vector<std::string> warnings;   // human-readable, each names the file (and line)
};

// Optional per-vertex outputs of the decoder: persistent vertex ids and velocities.
struct VertexExtras {
  std::vector<uint32_t> ids;                     // empty or one per vertex
  std::vector<std::array<float, 3>> velocities;  // empty or one per vertex
};

// Reads a mesh file, choosing the format by extension (.obj .ply .stl .gltf .glb, any case)
// and, for unknown extensions, by the file's first bytes. Files over 4 GiB are kLimitExceeded.
StatusOr<Mesh> read_mesh(const std::string& path, ReadReport* report = nullptr);

// Format readers on bytes already in memory. `name` is used in messages only (and, for .gltf,
// to find external buffers beside it).
StatusOr<Mesh> read_obj_text(std::string_view text, std::string_view name,
                             ReadReport* report = nullptr);
// `extras` (optional) receives the vertex properties "id" and "vx","vy","vz" when present.
StatusOr<Mesh> read_ply_bytes(std::span<const uint8_t> bytes, std::string_view name,
                              ReadReport* report = nullptr, VertexExtras* extras = nullptr);
StatusOr<Mesh> read_stl_bytes(std::span<const uint8_t> bytes, std::string_view name,
                              ReadReport* report = nullptr);
// `is_binary`: GLB container (true) or glTF JSON (false). `extras` (optional) receives the
// custom attributes "_ID" and "_VELOCITY", each kept only when every merged primitive has it.
StatusOr<Mesh> read_gltf_bytes(std::span<const uint8_t> bytes, std::string_view name,
                               bool is_binary, ReadReport* report = nullptr,
                               VertexExtras* extras = nullptr);

// Writers. All write to a temporary file and rename it into place on success.
// OBJ: "v x y z" with the shortest decimal that reads back to the same float, "f a b c".
Status write_obj(const std::string& path, const Mesh& mesh);
// Binary little-endian PLY; extras as vertex properties "id" (uint) and "vx","vy","vz" (float).
Status write_ply(const std::string& path, const Mesh& mesh, const VertexExtras* extras = nullptr);
// GLB with one TRIANGLES primitive (uint32 indices); a mesh with vertices but no triangles
// becomes one POINTS primitive, which read_mesh skips. Extras become the custom attributes
// "_ID" (SCALAR FLOAT: glTF 2.0 §3.7.2.1 forbids UNSIGNED_INT for application-specific
// semantics, so ids must be below 2^24 to be exact, else kInvalidArgument) and "_VELOCITY"
// (VEC3 FLOAT).
Status write_glb(const std::string& path, const Mesh& mesh, const VertexExtras* extras = nullptr);

// A GLB whose one primitive uses KHR_draco_mesh_compression, built by copying an existing
// Draco mesh payload (no re-encoding). `position_id` is the unique id of the payload's
// position attribute; `bbox` becomes the POSITION accessor's min/max; the counts are the
// Draco mesh's.
Status write_glb_draco(const std::string& path, std::span<const uint8_t> draco_payload,
                       uint32_t vertex_count, uint32_t triangle_count, const Box3f& bbox,
                       int position_id = 0);

// Debug scenes for the matcher tools: several meshes, each optionally with per-vertex RGBA
// colours (empty or one per vertex) and a translation, plus optional line segments (e.g. seed
// pairs) drawn in one colour.
struct SceneMesh {
  const Mesh* mesh = nullptr;
  std::vector<std::array<float, 4>> colors;
  std::array<float, 3> offset{};
  std::string name;
};
struct SceneLines {
  std::vector<std::array<Vec3f, 2>> segments;
  std::array<float, 4> color{1, 0, 0, 1};
  std::string name;
};
Status write_glb_scene(const std::string& path, std::span<const SceneMesh> meshes,
                       std::span<const SceneLines> lines = {});

}  // namespace mc
