// Implicit fields of the corpus kinds (see fields.h for the papers behind them). Every field
// is negative inside; the motions are chosen so that 30 frames (one second) show each kind's
// event: blobs merge and split about twice a second, droplets leave the pool and fall back
// within half a second, the torus and the cube turn by more than a radian.
#include "corpus/fields.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

namespace mc::corpus {
namespace {

using Eigen::Vector3d;
constexpr double kFrameSeconds = 1.0 / 30.0;
constexpr double kTwoPi = 6.283185307179586;

struct KindName {
  Kind kind;
  std::string_view name;
};
constexpr std::array<KindName, 6> kKindNames = {{{Kind::kStatic, "static"},
                                                 {Kind::kRigid, "rigid"},
                                                 {Kind::kBlobs, "blobs"},
                                                 {Kind::kSplash, "splash"},
                                                 {Kind::kTorus, "torus"},
                                                 {Kind::kCube, "cube"}}};

Vector3d random_unit(Random& rng) {
  for (;;) {
    const Vector3d v(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    const double n = v.norm();
    if (n > 0.1 && n <= 1.0) return v / n;
  }
}

// Polynomial smooth minimum with blend width k (Quilez 2013).
double smooth_min(double a, double b, double k) {
  const double h = std::clamp(0.5 + 0.5 * (b - a) / k, 0.0, 1.0);
  return b + (a - b) * h - k * h * (1.0 - h);
}

// A sphere of radius `radius` with Gaussian bumps: the lumpy shape of `static` and `rigid`.
struct LumpyShape {
  double radius = 0.5;
  std::vector<Vector3d> bump_centres;
  std::vector<double> bump_heights;

  double operator()(const Vector3d& p) const {
    double f = p.norm() - radius;
    for (size_t k = 0; k < bump_centres.size(); ++k)
      f -= bump_heights[k] * std::exp(-(p - bump_centres[k]).squaredNorm() / 0.06);
    return f;
  }
};

LumpyShape lumpy_shape(uint64_t seed) {
  Random rng(seed * 0x9e3779b97f4a7c15ULL + 1);
  LumpyShape s;
  for (int k = 0; k < 5; ++k) {
    s.bump_centres.push_back(s.radius * random_unit(rng));
    s.bump_heights.push_back(rng.uniform(0.06, 0.14));
  }
  return s;
}

// Rotation about a seeded axis by `rate` radians per second, and a small circular drift.
RigidTransform rigid_motion(uint64_t seed, uint32_t frame, double rate, double drift) {
  Random rng(seed * 0xbf58476d1ce4e5b9ULL + 7);
  const Vector3d axis = random_unit(rng);
  const double t = frame * kFrameSeconds;
  RigidTransform m;
  m.rotation = Eigen::AngleAxisd(rate * t, axis).toRotationMatrix();
  const double a = kTwoPi * 0.5 * t;
  m.translation = drift * Vector3d(std::sin(a), 1.0 - std::cos(a), 0.5 * std::sin(2 * a));
  return m;
}

// The field of a shape moved by `m`: f_frame(p) = f_ref(R^T (p - t)).
ScalarField moved(ScalarField rest, const RigidTransform& m) {
  const Eigen::Matrix3d rt = m.rotation.transpose();
  const Vector3d t = m.translation;
  return [rest = std::move(rest), rt, t](const Vector3d& p) { return rest(rt * (p - t)); };
}

FrameField static_field(uint64_t seed, uint32_t frame) {
  FrameField f;
  f.field = lumpy_shape(seed);
  Random rng(seed * 0x94d049bb133111ebULL + frame + 1);
  f.grid_jitter = Vector3d(rng.uniform(), rng.uniform(), rng.uniform());
  return f;
}

FrameField rigid_field(uint64_t seed, uint32_t frame) {
  FrameField f;
  f.transform = rigid_motion(seed, frame, 1.5, 0.12);
  f.field = moved(lumpy_shape(seed), *f.transform);
  return f;
}

// Metaballs: two pairs that approach, merge, and split again, and a fifth ball drifting
// between them. A ball of radius r alone has the surface |p - c| = r.
FrameField blobs_field(uint64_t seed, uint32_t frame) {
  Random rng(seed * 0xd6e8feb86659fd93ULL + 3);
  const double t = frame * kFrameSeconds;
  std::vector<Vector3d> centres;
  std::vector<double> radii;
  for (int pair = 0; pair < 2; ++pair) {
    const double phase = rng.uniform(0, kTwoPi);
    const double rate = rng.uniform(1.6, 2.2);
    const double d = 0.4 + 0.2 * std::cos(kTwoPi * rate * t / 2 + phase);
    const double y = pair == 0 ? 0.33 : -0.33;
    const double z = 0.15 * std::sin(kTwoPi * t + phase);
    const double r = rng.uniform(0.25, 0.29);
    centres.push_back({d, y, z});
    centres.push_back({-d, y, -z});
    radii.push_back(r);
    radii.push_back(r);
  }
  const double phase = rng.uniform(0, kTwoPi);
  centres.push_back({0.5 * std::sin(kTwoPi * 0.7 * t + phase), 0.0, 0.45});
  radii.push_back(0.2);
  FrameField f;
  f.field = [centres, radii](const Vector3d& p) {
    double sum = 0;
    for (size_t i = 0; i < centres.size(); ++i)
      sum += radii[i] * radii[i] / ((p - centres[i]).squaredNorm() + 1e-12);
    return 0.15 * (1.0 - sum);
  };
  return f;
}

// A pool of liquid in a box whose surface carries travelling waves, and droplets thrown up
// from it on ballistic paths that fall back in.
FrameField splash_field(uint64_t seed, uint32_t frame) {
  Random rng(seed * 0x2545f4914f6cdd1dULL + 5);
  const double t = frame * kFrameSeconds;
  const double kx = rng.uniform(2.5, 3.5), ky = rng.uniform(3.5, 4.5);
  struct Drop {
    Vector3d launch;
    double start, speed;
  };
  std::vector<Drop> drops;
  for (int k = 0; k < 3; ++k) {
    const double a = rng.uniform(0, kTwoPi), r = rng.uniform(0.1, 0.45);
    drops.push_back({{r * std::cos(a), r * std::sin(a), -0.2}, 0.1 + 0.25 * k, rng.uniform(1.9, 2.2)});
  }
  constexpr double kGravity = 8.0, kDropRadius = 0.08;
  std::vector<Vector3d> live;
  for (const Drop& d : drops) {
    const double tau = t - d.start;
    if (tau < 0 || tau > 2 * d.speed / kGravity) continue;
    live.push_back(d.launch + Vector3d(0, 0, d.speed * tau - 0.5 * kGravity * tau * tau));
  }
  FrameField f;
  f.field = [t, kx, ky, live](const Vector3d& p) {
    const double h = -0.2 + 0.05 * std::sin(kx * p.x() + 4 * t) + 0.04 * std::sin(ky * p.y() - 3 * t);
    double d = std::max({p.z() - h, std::abs(p.x()) - 0.8, std::abs(p.y()) - 0.8, -0.8 - p.z()});
    for (const Vector3d& c : live) d = smooth_min(d, (p - c).norm() - kDropRadius, 0.04);
    return d;
  };
  return f;
}

// A torus whose elliptic cross-section turns once around the ring (so the twist closes up)
// and wobbles over time. Genus 1 in every frame.
FrameField torus_field(uint64_t seed, uint32_t frame) {
  Random rng(seed * 0x9e3779b97f4a7c15ULL + 11);
  const double t = frame * kFrameSeconds;
  const double spin = rng.uniform(1.5, 2.5), wobble = rng.uniform(0.4, 0.7);
  FrameField f;
  f.field = [t, spin, wobble](const Vector3d& p) {
    constexpr double kRing = 0.55, kA = 0.25, kB = 0.12;
    const double phi = std::atan2(p.y(), p.x());
    const double u = std::hypot(p.x(), p.y()) - kRing, v = p.z();
    const double alpha = phi + spin * t + wobble * std::sin(phi) * std::sin(kTwoPi * t);
    const double cu = std::cos(alpha) * u + std::sin(alpha) * v;
    const double cv = -std::sin(alpha) * u + std::cos(alpha) * v;
    return (std::hypot(cu / kA, cv / kB) - 1.0) * kB;
  };
  return f;
}

// A rounded cube (half size 0.4, edge radius 0.1) turning about a seeded axis.
FrameField cube_field(uint64_t seed, uint32_t frame) {
  FrameField f;
  f.transform = rigid_motion(seed, frame, 1.2, 0.08);
  ScalarField rest = [](const Vector3d& p) {
    const Vector3d q = p.cwiseAbs() - Vector3d::Constant(0.4);
    return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0) - 0.1;
  };
  f.field = moved(std::move(rest), *f.transform);
  return f;
}

}  // namespace

uint64_t Random::next_u64() {
  uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

double Random::uniform() { return double(next_u64() >> 11) * 0x1.0p-53; }

StatusOr<Kind> parse_kind(std::string_view name) {
  for (const KindName& k : kKindNames)
    if (k.name == name) return k.kind;
  return invalid_argument("unknown kind '" + std::string(name) +
                          "' (expected static, rigid, blobs, splash, torus or cube)");
}

std::string_view kind_name(Kind kind) {
  for (const KindName& k : kKindNames)
    if (k.kind == kind) return k.name;
  return "unknown";
}

bool kind_has_transforms(Kind kind) { return kind == Kind::kRigid || kind == Kind::kCube; }

FrameField frame_field(Kind kind, uint64_t seed, uint32_t frame) {
  switch (kind) {
    case Kind::kStatic: return static_field(seed, frame);
    case Kind::kRigid: return rigid_field(seed, frame);
    case Kind::kBlobs: return blobs_field(seed, frame);
    case Kind::kSplash: return splash_field(seed, frame);
    case Kind::kTorus: return torus_field(seed, frame);
    case Kind::kCube: return cube_field(seed, frame);
  }
  return static_field(seed, frame);
}

}  // namespace mc::corpus
