// Tests of matcher/patch_pair (thesis ch. 4 end to end): a rigidly moved copy is matched with
// the ground-truth motion and near-zero error, on synthetic surfaces and on a corpus frame;
// malformed source regions come back invalid with a reason.
#include "matcher/patch_pair.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <map>
#include <random>

#include "matcher/preprocess.h"
#include "tests/matcher/disk_meshes.h"
#include "tests/matcher/test_meshes.h"

namespace mc::match {
namespace {

RigidTransform ground_truth() {
  RigidTransform x;
  x.rotation = Eigen::AngleAxisd(0.7, Vec3(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  x.translation = Vec3(0.4, -0.2, 0.9);
  return x;
}

Surface moved(const Surface& s, const RigidTransform& x) {
  Surface out = s;
  for (Vec3& p : out.positions) p = x.apply(p);
  return out;
}

// The corpus frames are plain `v x y z` / `f a b c` OBJ files; the matcher tests read them
// without the codec so that they build on their own.
bool read_plain_obj(const std::string& path, std::vector<std::array<float, 3>>& positions,
                    std::vector<Tri>& triangles) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if (tag == "v") {
      std::array<float, 3> p{};
      ls >> p[0] >> p[1] >> p[2];
      positions.push_back(p);
    } else if (tag == "f") {
      Tri t{};
      ls >> t[0] >> t[1] >> t[2];
      if (!ls || t[0] == 0 || t[1] == 0 || t[2] == 0) return false;
      triangles.push_back({t[0] - 1, t[1] - 1, t[2] - 1});
    }
  }
  return !positions.empty() && !triangles.empty();
}

double diagonal(const Surface& s) {
  Vec3 lo = s.positions[0], hi = lo;
  for (const Vec3& p : s.positions) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  return (hi - lo).norm();
}

PairOptions options_for(const Surface& s, double triangles) {
  PairOptions o;
  o.patch.area = triangles * s.area() / double(s.triangle_count());
  return o;
}

struct RigidStats {
  int tried = 0, valid = 0, good = 0;
  double worst_relative_error = 0.0;
};

RigidStats match_rigid_copy(const Surface& s, std::span<const uint32_t> seeds,
                            double patch_triangles) {
  const RigidTransform gt = ground_truth();
  const Surface t = moved(s, gt);
  const PatchContext cs = make_patch_context(s), ct = make_patch_context(t);
  const PairOptions o = options_for(s, patch_triangles);
  const double diag = diagonal(s);
  RigidStats st;
  std::map<std::string, int> reasons;
  for (uint32_t seed_triangle : seeds) {
    const SurfacePoint seed{seed_triangle, 1.0 / 3, 1.0 / 3};
    auto pair = match_patch_pair(s, cs, seed, t, ct, seed, o);
    EXPECT_TRUE(pair.ok()) << pair.status().to_string();
    if (!pair.ok()) continue;
    ++st.tried;
    ++reasons[pair->reason.substr(0, pair->reason.find(':'))];
    if (!pair->valid) continue;
    ++st.valid;
    const double angle = rotation_angle_between(pair->icp.transform.rotation, gt.rotation);
    const double shift = (pair->icp.transform.translation - gt.translation).norm();
    if (angle < M_PI / 180.0 && shift < 0.005 * diag) ++st.good;
    st.worst_relative_error = std::max(st.worst_relative_error, pair->error.e_tot_relative);
    EXPECT_GT(pair->error.source_coverage, 0.98);
    EXPECT_TRUE(pair->map.has_value());
  }
  for (const auto& [reason, count] : reasons)
    std::printf("  %3d %s\n", count, reason.empty() ? "valid" : reason.c_str());
  return st;
}

TEST(PatchPair, RigidCopyOfWavySurface) {
  const Surface s = test::grid_patch(40, 2.0, test::wave);
  std::vector<uint32_t> seeds;  // away from the mesh border, where the target cannot grow
  for (int k = 0; k < 10; ++k) seeds.push_back(uint32_t(2 * ((12 + 2 * k) * 40 + 12 + k)));
  const RigidStats st = match_rigid_copy(s, seeds, 300);
  EXPECT_EQ(st.tried, 10);
  EXPECT_GE(st.valid, 8);
  EXPECT_GE(st.good, st.valid * 9 / 10);
  EXPECT_LT(st.worst_relative_error, 1e-4);
}

TEST(PatchPair, RigidCopyOfCorpusFrame) {
  const std::string path = std::string(MC_SHARED_DIR) + "/corpus/real/horse-gallop/0001.obj";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "corpus not found: " << path;
  std::vector<std::array<float, 3>> positions;
  std::vector<Tri> triangles;
  ASSERT_TRUE(read_plain_obj(path, positions, triangles));
  auto clean = preprocess(positions, triangles);
  ASSERT_TRUE(clean.ok()) << clean.status().to_string();
  std::vector<uint32_t> seeds;
  for (uint32_t k = 0; k < 40; ++k)
    seeds.push_back(uint32_t((uint64_t(k) * 7919u) % clean->surface.triangle_count()));
  const RigidStats st = match_rigid_copy(clean->surface, seeds, 500);
  std::printf("horse rigid copy: %d tried, %d valid, %d within 1 deg / 0.5%% diag, worst rel %.3g\n",
              st.tried, st.valid, st.good, st.worst_relative_error);
  // Extraction and ICP reject some seeds on this mesh (counted above); of the valid pairs at
  // least 90% must carry the ground-truth motion.
  EXPECT_GE(st.valid, st.tried / 3);
  EXPECT_GE(st.good * 10, st.valid * 9);
}

// Real motion (horse-gallop 0001 -> 0002, the same triangle as seed on both frames): when the
// alignment with every boundary vertex anchored folds, anchoring every 2nd/4th/8th vertex
// rescues pairs (measured 23 valid of 40 against 19 with all anchors), and every pair that
// used fewer anchors passed the full validation (injective, inside the target).
TEST(PatchPair, FewerAnchorsRescueFoldingAlignments) {
  const std::string dir = std::string(MC_SHARED_DIR) + "/corpus/real/horse-gallop/";
  std::vector<std::array<float, 3>> pa, pb;
  std::vector<Tri> ta, tb;
  if (!read_plain_obj(dir + "0001.obj", pa, ta) || !read_plain_obj(dir + "0002.obj", pb, tb))
    GTEST_SKIP() << "no horse-gallop in ../shared";
  auto a = preprocess(pa, ta);
  auto b = preprocess(pb, tb);
  ASSERT_TRUE(a.ok() && b.ok());
  const Surface& sa = a->surface;
  const Surface& sb = b->surface;
  const PatchContext ca = make_patch_context(sa), cb = make_patch_context(sb);
  PairOptions all = options_for(sa, 500), fewer = all;
  all.max_anchor_stride = 1;
  int valid_all = 0, valid_fewer = 0, strided = 0;
  for (uint32_t k = 0; k < 40; ++k) {
    const SurfacePoint seed{uint32_t((uint64_t(k) * 7919u) % sa.triangle_count()), 1.0 / 3, 1.0 / 3};
    auto x = match_patch_pair(sa, ca, seed, sb, cb, seed, all);
    auto y = match_patch_pair(sa, ca, seed, sb, cb, seed, fewer);
    ASSERT_TRUE(x.ok() && y.ok());
    EXPECT_EQ(x->anchor_stride, 1);
    valid_all += x->valid;
    valid_fewer += y->valid;
    if (y->valid && y->anchor_stride > 1) {
      ++strided;
      EXPECT_TRUE(y->validation.valid());
      EXPECT_EQ(y->aligned.flipped, 0u);
    }
  }
  std::printf("horse 0001-0002: %d valid with all anchors, %d with fewer (%d strided)\n",
              valid_all, valid_fewer, strided);
  EXPECT_GE(valid_fewer, valid_all + 2);
  EXPECT_GE(strided, 2);
}

TEST(PatchPair, GenusOneRegionIsRejectedWithReason) {
  const Surface torus = test::punctured_torus(16, 12);
  const PatchContext ctx = make_patch_context(torus);
  PairOptions o;
  o.patch.area = 2.0 * torus.area();  // grows over the whole handle
  o.patch.trim = false;               // validate only: the handle must be reported
  auto pair = match_patch_pair(torus, ctx, {5, 0.3, 0.3}, torus, ctx, {5, 0.3, 0.3}, o);
  ASSERT_TRUE(pair.ok()) << pair.status().to_string();
  EXPECT_FALSE(pair->valid);
  EXPECT_NE(pair->reason.find("source_patch"), std::string::npos) << pair->reason;
}

TEST(PatchPair, BadArgumentsFail) {
  const Surface s = test::grid_patch(4);
  const PatchContext ctx = make_patch_context(s);
  PairOptions o;
  o.patch.area = 0.1;
  o.expansion_factor = 0.5;
  EXPECT_EQ(match_patch_pair(s, ctx, {0, 0, 0}, s, ctx, {0, 0, 0}, o).status().code(),
            StatusCode::kInvalidArgument);
  o.expansion_factor = 1.5;
  EXPECT_FALSE(match_patch_pair(s, ctx, {999, 0, 0}, s, ctx, {0, 0, 0}, o).ok());
}

}  // namespace
}  // namespace mc::match
