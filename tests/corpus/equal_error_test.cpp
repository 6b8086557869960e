// Tests of bench/equal_error.h, the "ratio at equal error" of mcbench: exact at curve
// points, log-log interpolation between them, no extrapolation outside the curve.
#include "bench/equal_error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace mc::bench {
namespace {

// Each qp step halves the error and adds 10% bytes.
std::vector<RatePoint> curve() {
  std::vector<RatePoint> c;
  for (int qp = 8; qp <= 12; ++qp)
    c.push_back({qp, 1000.0 * std::pow(1.1, qp - 8), 1e-3 * std::pow(0.5, qp - 8)});
  return c;
}

TEST(EqualError, ExactAtCurvePoints) {
  const std::vector<RatePoint> c = curve();
  for (const RatePoint& p : c) {
    const EqualError e = equal_error(c, p.rms);
    ASSERT_TRUE(e.bytes.has_value());
    EXPECT_NEAR(*e.bytes, p.bytes, 1e-9 * p.bytes);
    EXPECT_NEAR(e.qp, p.qp, 1e-12);
  }
}

TEST(EqualError, InterpolatesLogBytesInLogRms) {
  const std::vector<RatePoint> c = curve();
  // Halfway in log(rms) between qp 9 and 10: geometric mean of the bytes.
  const EqualError e = equal_error(c, std::sqrt(c[1].rms * c[2].rms));
  ASSERT_TRUE(e.bytes.has_value());
  EXPECT_NEAR(*e.bytes, std::sqrt(c[1].bytes * c[2].bytes), 1e-9);
  EXPECT_NEAR(e.qp, 9.5, 1e-12);
}

TEST(EqualError, NoExtrapolation) {
  const std::vector<RatePoint> c = curve();
  EXPECT_FALSE(equal_error(c, 2 * c.front().rms).bytes.has_value());
  EXPECT_FALSE(equal_error(c, 0.5 * c.back().rms).bytes.has_value());
  EXPECT_FALSE(equal_error(c, 0.0).bytes.has_value());
  EXPECT_FALSE(equal_error(c, std::nan("")).bytes.has_value());
  EXPECT_FALSE(equal_error(std::vector<RatePoint>{}, 1e-4).bytes.has_value());
}

}  // namespace
}  // namespace mc::bench
