// Implicit fields of the corpus kinds: for each kind and time, a scalar function of space that
// is negative inside the shape, positive outside, and zero on its surface. The generator
// extracts the zero level of each frame's field independently (extract.h), so every frame is
// a fresh triangulation. Rigid kinds also give the ground-truth motion of every frame.
//
// Fields: metaballs after Blinn, "A generalization of algebraic surface drawing" (ACM TOG
// 1982), with inverse-square kernels; signed distances of a rounded box and an elliptic torus
// after Hart, "Sphere tracing" (The Visual Computer 1996); the polynomial smooth minimum of
// Quilez ("smooth minimum", 2013) to join droplets to the pool.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <functional>
#include <optional>
#include <string_view>

#include "base/status.h"

namespace mc::corpus {

enum class Kind { kStatic, kRigid, kBlobs, kSplash, kTorus, kCube };

// Parses "static", "rigid", "blobs", "splash", "torus", "cube".
StatusOr<Kind> parse_kind(std::string_view name);
std::string_view kind_name(Kind kind);
// Whether the kind writes a ground-truth transform per frame (rigid, cube).
bool kind_has_transforms(Kind kind);

// p_frame = rotation * p_ref + translation, p_ref in the shape's rest coordinates (frame 0
// has the identity transform, so the rest coordinates are frame 0's coordinates).
struct RigidTransform {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
};

using ScalarField = std::function<double(const Eigen::Vector3d&)>;

// One frame's field: the function to extract, the grid offset jitter in voxel units
// ([0, 1) per axis; nonzero only for `static`), and the motion for rigid kinds.
struct FrameField {
  ScalarField field;
  Eigen::Vector3d grid_jitter = Eigen::Vector3d::Zero();
  std::optional<RigidTransform> transform;
};

// The field of `frame` (0-based; frames are 1/30 s apart, so the motion does not depend on
// the sequence length). Shapes lie inside the cube [-0.95, 0.95]^3; the same (kind, seed,
// frame) gives the same field.
FrameField frame_field(Kind kind, uint64_t seed, uint32_t frame);

// A deterministic pseudo-random source that gives the same numbers on every platform (the
// standard distributions are implementation-defined): splitmix64 after Steele, Lea and Flood,
// "Fast splittable pseudorandom number generators" (OOPSLA 2014).
class Random {
 public:
  explicit Random(uint64_t seed) : state_(seed) {}
  uint64_t next_u64();
  // Uniform in [0, 1) with 53 random bits.
  double uniform();
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

 private:
  uint64_t state_;
};

}  // namespace mc::corpus
