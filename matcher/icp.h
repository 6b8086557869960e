// Rigid alignment of a source patch to a target patch: thesis §4.1, Algorithm 3 with the
// point-to-surface error of eq. 4.2 (Chen & Medioni 1992 [CM92] point-to-plane ICP; the
// thesis used Kjer & Wilm 2010 [KW10]), accelerated by a k-d tree (Zhang 1994 [Zha94]; here
// nanoflann over the target vertices).
//
// Each iteration pairs every source vertex with its closest point on the target TRIANGLES
// (exact point-triangle distance, Ericson 2005, over the triangles around the nearest target
// vertices), rejects pairs (Rusinkiewicz & Levoy 2001, "Efficient variants of the ICP
// algorithm"): farther than `outlier_factor` x the median pair distance, normals more than
// `max_normal_angle_deg` apart, or closest point on the target's open boundary (Turk & Levoy
// 1994), then solves the linearised eq. 4.2 (small-angle rotation) for the six degrees of
// freedom. The optional soft constraint (thesis ch. 7, "ICP modification") adds weighted
// point-to-point terms pulling given source points toward given target points.
//
// Options beyond the thesis, both measured in spec/MATCHING.md: the symmetric objective of
// Rusinkiewicz 2019 ("A symmetric objective function for ICP") instead of eq. 4.2, and the
// geometric stability of the final pairing (Gelfand et al. 2003), which the pair matcher uses
// to re-estimate an unstable motion on larger regions (matcher/patch_pair).
//
// Initial alignment from the seed pair (§4.1 with the refinement): translation maps
// the source seed point onto the target seed point; rotation maps the source local frame
// (seed normal plus principal axes of the area-weighted covariance of the patch within a
// common geodesic radius) onto the target's. The frame's in-plane axes are defined up to
// sign (and up to a swap when the two in-plane variances are close), so every candidate is
// refined and the one with the lowest RMS wins: large rotations between frames converge.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <span>
#include <vector>

#include "base/status.h"
#include "matcher/patch_extract.h"
#include "matcher/surface.h"

namespace mc::match {

// p' = rotation * p + translation.
struct RigidTransform {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Vec3 apply(const Vec3& p) const { return rotation * p + translation; }
  RigidTransform inverse() const {
    return {rotation.transpose(), -(rotation.transpose() * translation)};
  }
  // (this * other)(p) = this(other(p)).
  RigidTransform operator*(const RigidTransform& other) const {
    return {rotation * other.rotation, rotation * other.translation + translation};
  }
};

// Rotation angle (radians) of a.rotation^T b.rotation: how far apart two rotations are.
double rotation_angle_between(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);

// The per-pair residual ICP minimises.
enum class IcpObjective : uint8_t {
  // Eq. 4.2 as the thesis writes it: (R s + t - q) . n_q with n_q the normal of the closest
  // target triangle (Chen & Medioni 1992).
  kPointToPlane,
  // Symmetric point-to-plane (Rusinkiewicz, "A symmetric objective function for ICP", 2019):
  // (R s + t - q) . (R n_s + n_q) with vertex normals on the source and normals interpolated
  // from the target's vertex normals at q; both sides rotate by half of the step. Zero for
  // points on a common circle, so re-tessellated curved surfaces do not pull sideways.
  kSymmetric,
};

struct IcpOptions {
  int max_iterations = 60;
  // Converged when an iteration moves every source point by less than
  // `convergence` x the source patch's bounding-box diagonal.
  double convergence = 1e-7;
  // Also converged when the pairing cycles: over the last `cycle_window` iterations every
  // source point stayed within `cycle_tolerance` x the diagonal of where the best of those
  // iterates (lowest point RMS / inlier fraction) puts it; that iterate is the result. Non-
  // rigid motion makes point-to-plane ICP hop between nearly equal pairings forever.
  // 0: off.
  double cycle_tolerance = 1e-3;
  int cycle_window = 6;
  double outlier_factor = 3.0;        // reject pairs beyond factor x median distance ...
  double min_outlier_distance = 0.0;  // ... but never below this distance (0: 1e-4 x the
                                      // source patch's bounding-box diagonal)
  double max_normal_angle_deg = 75.0;
  bool reject_target_boundary = true;
  int nearest_vertices = 4;           // target vertices whose triangles are searched
  double min_inlier_fraction = 0.2;   // fewer inliers: the result is not converged
  IcpObjective objective = IcpObjective::kPointToPlane;
  // Weight of a point-to-point term |R s + t - q|^2 added to each pair's plane residual
  // (eq. 4.1 beside 4.2; 0: pure eq. 4.2). Tangential sliding then costs a little, which damps
  // the limit cycles point-to-plane falls into when the motion is not rigid.
  double point_weight = 0.0;
  // icp_align only: pair at most about this many source vertices (every k-th vertex;
  // Rusinkiewicz & Levoy 2001 uniform sampling); 0: all of them.
  size_t max_source_points = 0;
};

// Soft constraint (ch. 7): adds weight * sum |R s_i + t - q_i|^2 to eq. 4.2.
struct IcpConstraint {
  std::vector<Vec3> source_points;
  std::vector<Vec3> target_points;
  double weight = 0.0;
};

struct IcpResult {
  RigidTransform transform;  // source -> target
  double rms = 0.0;          // point-to-plane RMS over the inliers of the last pairing
  double rms_point = 0.0;    // point-to-surface (closest point) RMS over the same inliers
  int iterations = 0;
  bool converged = false;
  size_t inliers = 0;
  double inlier_fraction = 0.0;
  // Geometric stability of the final pairing (Gelfand, Ikemoto, Rusinkiewicz, Levoy,
  // "Geometrically stable sampling for the ICP algorithm", 2003): smallest over largest
  // eigenvalue of the 6x6 point-to-plane covariance with positions centred and scaled to unit
  // RMS radius. Near 0 the fit cannot see some motion (a plane slides, a sphere or cylinder
  // turns about its axis) and the transform along it is set by noise.
  double stability = 0.0;
};

// ICP from a given initial transform (e.g. identity, the codec's small-motion fast path).
// Fails for empty patches, mismatched constraint arrays or a non-finite result.
StatusOr<IcpResult> icp_align(const Surface& source, const Surface& target,
                              const RigidTransform& initial, const IcpOptions& options = {},
                              const IcpConstraint* constraint = nullptr);

// A target surface made ready once for many icp_align() calls against it: its k-d tree,
// incidence, normals and open-boundary features. The encoder aligns every component and
// every region of a deforming component (about 300 triangles each) to the same new frame;
// building these per call made that quadratic in the frame's size (a 30k-vertex frame of
// blobs: about 200 regions, four alignments each). It reads `target`, which must outlive it,
// and serves one call at a time (a query keeps state).
class IcpTarget {
 public:
  // kInvalidArgument for a target without triangles, with a corner out of range or a
  // non-finite position (as icp_align()).
  static StatusOr<IcpTarget> make(const Surface& target);
  IcpTarget(IcpTarget&&) noexcept;
  IcpTarget& operator=(IcpTarget&&) noexcept;
  ~IcpTarget();

  const Surface& surface() const;

 private:
  struct Impl;
  explicit IcpTarget(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
  friend StatusOr<IcpResult> icp_align(const Surface&, const IcpTarget&, const RigidTransform&,
                                       const IcpOptions&, const IcpConstraint*);
};

// icp_align() against a prepared target: the same result as against its surface.
StatusOr<IcpResult> icp_align(const Surface& source, const IcpTarget& target,
                              const RigidTransform& initial, const IcpOptions& options = {},
                              const IcpConstraint* constraint = nullptr);

// Local frame at a patch's seed: columns (e1, e2, n), right-handed, n along the area-weighted
// normal near the seed; e1, e2 the in-plane principal axes of the covariance of the patch's
// triangles within geodesic `radius` of the seed (the whole patch when radius <= 0).
// `ambiguous` is set when the two in-plane variances are within 25% of each other.
Eigen::Matrix3d seed_frame(const Patch& patch, double radius, bool* ambiguous = nullptr);

// The candidate initial transforms of a seed pair (2 or 4, see the file comment).
std::vector<RigidTransform> seed_alignments(const Patch& source, const Patch& target);

// ICP of a patch pair from its seeds: a coarse pass on about 100 source vertices over the
// seed_alignments() candidates by successive halving (3 iterations each, 5 more for those
// within twice the best point RMS / inlier fraction, at most two), then the best one refined
// on all source vertices to convergence.
StatusOr<IcpResult> icp_from_seeds(const Patch& source, const Patch& target,
                                   const IcpOptions& options = {},
                                   const IcpConstraint* constraint = nullptr);

}  // namespace mc::match
