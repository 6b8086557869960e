// Equal-error reading of a rate-distortion curve, for bench/mcbench: the size a reference
// codec (per-frame Draco) needs at a given RMS error, interpolating log(bytes) linearly in
// log(RMS) between the two integer quantizations whose errors bracket it (the
// piecewise-linear variant of Bjontegaard's BD-rate, VCEG-M33, 2001). No extrapolation.
#pragma once

#include <cmath>
#include <cstdint>
#include <optional>
#include <span>

namespace mc::bench {

struct RatePoint {
  int qp = 0;
  double bytes = 0;
  double rms = 0;
};

struct EqualError {
  std::optional<double> bytes;  // empty when rms lies outside the curve or is not positive
  double qp = 0;                // fractional qp of the interpolated point
};

// `curve` in increasing qp (so decreasing error). The first bracketing pair is used.
inline EqualError equal_error(std::span<const RatePoint> curve, double rms) {
  EqualError out;
  if (!(rms > 0) || !std::isfinite(rms)) return out;
  for (size_t i = 0; i + 1 < curve.size(); ++i) {
    const RatePoint& a = curve[i];  // lower qp: larger error, fewer bytes
    const RatePoint& b = curve[i + 1];
    const double hi = a.rms, lo = b.rms;
    if (!(hi > 0 && lo > 0 && a.bytes > 0 && b.bytes > 0) || rms > hi || rms < lo) continue;
    const double t =
        hi == lo ? 0.0 : (std::log(hi) - std::log(rms)) / (std::log(hi) - std::log(lo));
    out.bytes = std::exp((1 - t) * std::log(a.bytes) + t * std::log(b.bytes));
    out.qp = a.qp + t * (b.qp - a.qp);
    return out;
  }
  return out;
}

}  // namespace mc::bench
