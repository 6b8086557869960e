#include "codec/same_connectivity.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "matcher/point_kd_tree.h"

namespace mc {
namespace {

// A triangle as a key independent of which corner comes first (orientation kept).
uint64_t triangle_key(uint32_t a, uint32_t b, uint32_t c, uint32_t n) {
  while (a > b || a > c) {
    const uint32_t t = a;
    a = b, b = c, c = t;
  }
  return (uint64_t(a) * n + b) * n + c;
}

// Reference vertex -> previous-input vertex; empty unless a bijection carrying every
// reference triangle onto an input triangle. A vertex whose nearest input vertex is clearly
// nearest (under half the distance of the next) and claimed by no other vertex takes it; the
// others (vertices that quantization put on one point, or moved by more than half their
// spacing) take the third corner of the input triangle across an edge whose ends are mapped.
std::vector<uint32_t> vertex_map(const Mesh& reference, const Mesh& input) {
  const size_t n = input.vertex_count();
  if (reference.vertex_count() != n || reference.triangle_count() != input.triangle_count() ||
      n == 0 || n > (1u << 21))  // the key packs three indices into 64 bits
    return {};
  std::vector<match::Vec3> points(n);
  for (size_t v = 0; v < n; ++v)
    points[v] = {double(input.positions[v][0]), double(input.positions[v][1]),
                 double(input.positions[v][2])};
  const match::PointCloud cloud{&points};
  match::PointKdTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  tree.buildIndex();
  constexpr uint32_t kUnmapped = UINT32_MAX;
  std::vector<uint32_t> map(n, kUnmapped), nearest(n, 0), claims(n, 0);
  std::vector<uint8_t> clear(n, 0);
  for (size_t v = 0; v < n; ++v) {
    uint32_t idx[2];
    double d2[2];
    const Vec3f& p = reference.positions[v];
    const double query[3] = {double(p[0]), double(p[1]), double(p[2])};
    const size_t found = tree.knnSearch(query, 2, idx, d2);
    if (found == 0) return {};
    nearest[v] = idx[0];
    // Clear: the nearest input vertex is less than half as far as the next one.
    clear[v] = found == 1 || d2[0] < 0.25 * d2[1];
    ++claims[idx[0]];
  }
  for (size_t v = 0; v < n; ++v)
    if (clear[v] && claims[nearest[v]] == 1) map[v] = nearest[v];
  // Directed input edge (a, b) -> the third corner of its triangle.
  std::unordered_map<uint64_t, uint32_t> across;
  across.reserve(3 * input.triangle_count());
  for (const Triangle& t : input.triangles)
    for (int k = 0; k < 3; ++k)
      across[uint64_t(t[size_t(k)]) * n + t[size_t((k + 1) % 3)]] = t[size_t((k + 2) % 3)];
  for (bool progress = true; progress;) {
    progress = false;
    for (const Triangle& t : reference.triangles)
      for (int k = 0; k < 3; ++k) {
        const uint32_t a = t[size_t(k)], b = t[size_t((k + 1) % 3)], c = t[size_t((k + 2) % 3)];
        if (map[c] != kUnmapped || map[a] == kUnmapped || map[b] == kUnmapped) continue;
        const auto it = across.find(uint64_t(map[a]) * n + map[b]);
        if (it == across.end()) return {};
        map[c] = it->second;
        progress = true;
      }
  }
  std::vector<uint8_t> hit(n, 0);
  for (uint32_t m : map) {
    if (m == kUnmapped || hit[m]) return {};
    hit[m] = 1;
  }
  std::unordered_set<uint64_t> triangles;
  triangles.reserve(input.triangle_count());
  for (const Triangle& t : input.triangles)
    triangles.insert(triangle_key(t[0], t[1], t[2], uint32_t(n)));
  for (const Triangle& t : reference.triangles)
    if (!triangles.count(triangle_key(map[t[0]], map[t[1]], map[t[2]], uint32_t(n)))) return {};
  return map;
}

// The rotation and translation that best take `from` onto `to` in least squares (Kabsch).
void best_rigid_motion(const std::vector<Eigen::Vector3d>& from,
                       const std::vector<Eigen::Vector3d>& to, std::array<double, 9>& rotation,
                       std::array<double, 3>& translation) {
  Eigen::Vector3d cf = Eigen::Vector3d::Zero(), ct = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < from.size(); ++i) cf += from[i], ct += to[i];
  cf /= double(from.size());
  ct /= double(from.size());
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < from.size(); ++i) h += (from[i] - cf) * (to[i] - ct).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  Eigen::Matrix3d r = svd.matrixV() * d * svd.matrixU().transpose();
  if (!r.allFinite()) r.setIdentity();
  const Eigen::Vector3d t = ct - r * cf;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) rotation[size_t(3 * i + j)] = r(i, j);
    translation[size_t(i)] = std::isfinite(t[i]) ? t[i] : 0.0;
  }
}

Eigen::Vector3d as_vector(const Vec3f& p) { return {double(p[0]), double(p[1]), double(p[2])}; }

}  // namespace

StatusOr<std::optional<PredictedFrame>> predict_same_connectivity(const DecodedFrame& reference,
                                                                  const Mesh& previous_input,
                                                                  const Mesh& frame,
                                                                  const KeyframeSettings& settings,
                                                                  double max_error) {
  const Mesh& r = reference.mesh;
  if (frame.vertex_count() != previous_input.vertex_count() ||
      frame.triangles != previous_input.triangles || r.triangles.empty())
    return std::optional<PredictedFrame>();
  // The canonical order below is the reference's own only when every vertex is in a triangle.
  std::vector<uint8_t> used(r.vertex_count(), 0);
  for (const Triangle& t : r.triangles)
    for (uint32_t v : t)
      if (v < used.size()) used[v] = 1;
  if (std::find(used.begin(), used.end(), 0) != used.end()) return std::optional<PredictedFrame>();
  const std::vector<uint32_t> map = vertex_map(r, previous_input);
  if (map.empty()) return std::optional<PredictedFrame>();

  std::vector<Eigen::Vector3d> from(r.vertex_count()), to(r.vertex_count());
  for (size_t v = 0; v < r.vertex_count(); ++v) {
    from[v] = as_vector(r.positions[v]);
    to[v] = as_vector(frame.positions[map[v]]);
  }
  std::array<double, 9> rotation;
  std::array<double, 3> translation;
  best_rigid_motion(from, to, rotation, translation);
  const double step = residual_step(r, settings.quantization_bits);
  StatusOr<PatchMotion> motion =
      quantize_motion(rotation, translation, step, ResidualMode::kVector);
  if (!motion.ok()) return std::optional<PredictedFrame>();  // a translation beyond the format
  const RigidMotion moved = dequantize_motion(*motion, step);

  PredictedFrame plan;
  plan.labels.assign(r.triangle_count(), 1);
  plan.patches = {*motion};
  // Every vertex of a decoded frame is in a triangle, so the canonical order (reused vertices
  // ascending) is the reference's own order.
  plan.residuals.reserve(3 * r.vertex_count());
  for (size_t v = 0; v < r.vertex_count(); ++v) {
    const std::array<double, 3> p = moved.apply({from[v][0], from[v][1], from[v][2]});
    for (int a = 0; a < 3; ++a) {
      const double q = std::round((to[v][a] - p[size_t(a)]) / step);
      if (!(std::abs(q) < double(1 << 30))) return std::optional<PredictedFrame>();
      plan.residuals.push_back(int32_t(q));
    }
  }
  // The promise of --max-error, on what the decoder will output: with the triangles in
  // correspondence, the largest vertex distance bounds the Hausdorff distance.
  MC_ASSIGN_OR_RETURN(const std::vector<uint8_t> bytes, serialize_predicted_frame(plan, r));
  MC_ASSIGN_OR_RETURN(
      const DecodedFrame decoded,
      decode_predicted_frame(bytes, reference, settings.quantization_bits, uint64_t(1) << 28));
  if (decoded.mesh.vertex_count() != r.vertex_count()) return std::optional<PredictedFrame>();
  const double bound = max_error * bounding_box(frame).diagonal();
  for (size_t v = 0; v < r.vertex_count(); ++v)
    if (!((as_vector(decoded.mesh.positions[v]) - to[v]).norm() <= bound))
      return std::optional<PredictedFrame>();
  return std::optional<PredictedFrame>(std::move(plan));
}

}  // namespace mc
