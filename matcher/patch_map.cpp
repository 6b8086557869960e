// Bijective source <-> target patch map through aligned parametrizations (thesis §4.2) and
// the uniform-grid point location it rests on.
#include "matcher/patch_map.h"

#include <algorithm>
#include <cmath>

namespace mc::match {

Eigen::Vector3d planar_barycentrics(const Vec2& p, const Vec2& a, const Vec2& b, const Vec2& c) {
  const double area = signed_area(a, b, c);
  if (!(std::abs(area) > 0.0)) return {-1.0, -1.0, -1.0};
  const double w1 = signed_area(a, p, c) / area, w2 = signed_area(a, b, p) / area;
  return {1.0 - w1 - w2, w1, w2};
}

TriangleGrid::TriangleGrid(std::span<const Vec2> uv, std::span<const Tri> triangles)
    : uv_(uv), tris_(triangles), stamp_(triangles.size(), 0) {
  if (triangles.empty()) return;
  Vec2 lo = uv[triangles[0][0]], hi = lo;
  std::vector<std::array<Vec2, 2>> boxes(triangles.size());
  for (size_t t = 0; t < triangles.size(); ++t) {
    Vec2 a = uv[triangles[t][0]], b = a;
    for (uint32_t v : triangles[t]) a = a.cwiseMin(uv[v]), b = b.cwiseMax(uv[v]);
    boxes[t] = {a, b};
    lo = lo.cwiseMin(a), hi = hi.cwiseMax(b);
  }
  lo_ = lo;
  const Vec2 ext = (hi - lo).cwiseMax(Vec2::Constant(1e-300));
  // About one triangle per cell, coarsened while the references exceed the budget.
  double cells = double(triangles.size());
  auto span_of = [&](const std::array<Vec2, 2>& bx) {
    return (cell_x(bx[1].x()) - cell_x(bx[0].x()) + 1) * (cell_y(bx[1].y()) - cell_y(bx[0].y()) + 1);
  };
  for (;;) {
    cell_ = std::max(std::sqrt(ext.x() * ext.y() / cells), std::max(ext.x(), ext.y()) / 4096.0);
    nx_ = size_t(ext.x() / cell_) + 1, ny_ = size_t(ext.y() / cell_) + 1;
    size_t refs = 0;
    for (const auto& bx : boxes) refs += span_of(bx);
    if (refs <= 64 * triangles.size() + 1024 || cells < 2.0) break;
    cells /= 4.0;
  }
  offsets_.assign(nx_ * ny_ + 1, 0);
  auto each_cell = [&](size_t t, auto&& fn) {
    for (size_t y = cell_y(boxes[t][0].y()); y <= cell_y(boxes[t][1].y()); ++y)
      for (size_t x = cell_x(boxes[t][0].x()); x <= cell_x(boxes[t][1].x()); ++x)
        fn(y * nx_ + x);
  };
  for (size_t t = 0; t < boxes.size(); ++t) each_cell(t, [&](size_t c) { ++offsets_[c + 1]; });
  for (size_t c = 0; c < nx_ * ny_; ++c) offsets_[c + 1] += offsets_[c];
  items_.resize(offsets_.back());
  std::vector<uint32_t> fill(offsets_.begin(), offsets_.end() - 1);
  for (size_t t = 0; t < boxes.size(); ++t)
    each_cell(t, [&](size_t c) { items_[fill[c]++] = uint32_t(t); });
}

namespace {
size_t clamp_cell(double v, size_t n) {
  if (!(v > 0.0)) return 0;  // also NaN
  return v >= double(n - 1) ? n - 1 : size_t(v);
}
}  // namespace

size_t TriangleGrid::cell_x(double x) const { return clamp_cell((x - lo_.x()) / cell_, nx_); }
size_t TriangleGrid::cell_y(double y) const { return clamp_cell((y - lo_.y()) / cell_, ny_); }

void TriangleGrid::candidates(const Vec2& lo, const Vec2& hi, std::vector<uint32_t>& out) const {
  out.clear();
  if (nx_ == 0) return;
  if (++epoch_ == 0) std::fill(stamp_.begin(), stamp_.end(), 0), epoch_ = 1;
  for (size_t y = cell_y(lo.y()); y <= cell_y(hi.y()); ++y)
    for (size_t x = cell_x(lo.x()); x <= cell_x(hi.x()); ++x)
      for (uint32_t k = offsets_[y * nx_ + x]; k < offsets_[y * nx_ + x + 1]; ++k) {
        const uint32_t t = items_[k];
        if (stamp_[t] != epoch_) stamp_[t] = epoch_, out.push_back(t);
      }
}

std::optional<SurfacePoint> TriangleGrid::locate(const Vec2& p, double eps) const {
  if (nx_ == 0 || !p.allFinite()) return std::nullopt;
  const size_t c = cell_y(p.y()) * nx_ + cell_x(p.x());
  double best = -eps;
  std::optional<SurfacePoint> out;
  for (uint32_t k = offsets_[c]; k < offsets_[c + 1]; ++k) {
    const Tri& t = tris_[items_[k]];
    const Eigen::Vector3d w = planar_barycentrics(p, uv_[t[0]], uv_[t[1]], uv_[t[2]]);
    if (w.minCoeff() < best) continue;
    best = w.minCoeff();
    const Eigen::Vector3d cl = w.cwiseMax(0.0) / w.cwiseMax(0.0).sum();
    out = SurfacePoint{items_[k], cl(1), cl(2)};
  }
  return out;
}

StatusOr<PatchMap> PatchMap::create(std::vector<Vec2> source_uv, std::vector<Tri> source_tris,
                                    std::vector<Vec2> target_uv, std::vector<Tri> target_tris) {
  auto check = [](const std::vector<Vec2>& uv, const std::vector<Tri>& tris) {
    if (tris.empty()) return invalid_argument("patch_map: empty triangulation");
    for (const Tri& t : tris)
      for (uint32_t v : t)
        if (v >= uv.size()) return invalid_argument("patch_map: triangle index out of range");
    for (const Vec2& p : uv)
      if (!p.allFinite()) return invalid_argument("patch_map: non-finite coordinates");
    return Status::ok_status();
  };
  MC_RETURN_IF_ERROR(check(source_uv, source_tris));
  MC_RETURN_IF_ERROR(check(target_uv, target_tris));
  PatchMap m;
  m.source_uv_ = std::move(source_uv), m.source_tris_ = std::move(source_tris);
  m.target_uv_ = std::move(target_uv), m.target_tris_ = std::move(target_tris);
  m.source_grid_ = TriangleGrid(m.source_uv_, m.source_tris_);
  m.target_grid_ = TriangleGrid(m.target_uv_, m.target_tris_);
  return m;
}

Vec2 PatchMap::interpolate(const std::vector<Vec2>& uv, const std::vector<Tri>& tris,
                           const SurfacePoint& p) {
  const Tri& t = tris[p.triangle];
  return (1.0 - p.u - p.v) * uv[t[0]] + p.u * uv[t[1]] + p.v * uv[t[2]];
}

std::optional<SurfacePoint> PatchMap::to_target(const SurfacePoint& p) const {
  if (p.triangle >= source_tris_.size()) return std::nullopt;
  return target_grid_.locate(source_uv(p));
}

std::optional<SurfacePoint> PatchMap::to_source(const SurfacePoint& p) const {
  if (p.triangle >= target_tris_.size()) return std::nullopt;
  return source_grid_.locate(target_uv(p));
}

}  // namespace mc::match
