#include "codec/mesh.h"

#include <gtest/gtest.h>

#include <cmath>

namespace mc {
namespace {

TEST(BoundingBox, EmptyMeshHasInvalidBox) {
  Mesh mesh;
  Box3f box = bounding_box(mesh);
  EXPECT_FALSE(box.valid());
  EXPECT_EQ(box.diagonal(), 0.0);
}

TEST(BoundingBox, CoversAllPointsAndMeasuresDiagonal) {
  Mesh mesh;
  mesh.positions = {{1, 2, 3}, {-1, 0, 5}, {4, -2, 3}};
  Box3f box = bounding_box(mesh);
  ASSERT_TRUE(box.valid());
  EXPECT_EQ(box.min, (Vec3f{-1, -2, 3}));
  EXPECT_EQ(box.max, (Vec3f{4, 2, 5}));
  EXPECT_NEAR(box.diagonal(), std::sqrt(25.0 + 16.0 + 4.0), 1e-12);
}

}  // namespace
}  // namespace mc
