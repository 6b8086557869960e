// Rotation-invariant spherical Gabor descriptors of shell voxels: thesis §3.2, eqs. 3.3-3.17
// and Algorithm 2, after Skibbe, Reisert, Schmidt, Ronneberger, Burkhardt, "Fast rotation
// invariant 3D feature computation utilizing efficient local neighborhood operators", PAMI
// 2012 [SRS+11], and the spherical tensor calculus of Reisert & Burkhardt, "Spherical tensor
// calculus for local adaptive filtering" (2009) [AF09].
//
// Per radial frequency k = 1..k_max: the voxel field α is cross-correlated with the rank-0
// Gabor kernel G_s^0(r, k) = j0(k r / σ) exp(-r² / (s σ²)) (eq. 3.13) in the β³ window, giving
// a_k^0 (eq. 3.14 with l = 0). The rank is raised by the spherical derivative ∇¹ of eq. 3.9,
// discretised by the central differences of eq. 3.10 as in Algorithm 2, l_max times
// (eq. 3.15), each time on a band one voxel thinner around the shell, so every stencil has its
// neighbours. a_k^l is scaled by (σ / k)^l (eq. 3.14) and its power ||a_k^l||² (eq. 3.5) is the
// entry A_{k,l} (eq. 3.16); two voxels compare by the L1 distance E_{k,l} (eq. 3.17).
//
// Choices where the thesis is silent or where following it literally fails (spec/MATCHING.md,
// "Matcher I"): s = 1; the β³ window is cut to its inscribed ball (radius β/2) so the kernel
// has no cube-shaped anisotropy; A has the columns l = 0..l_max (eq. 3.16 prints l from 1 with
// a repeated first column); ∇¹ is used unconjugated, which gives the same powers as the
// conjugate ∇̄¹ of eq. 3.14 on a real field; and each A_{k,l} is divided by the energy of its
// kernel Σ ||∇^l G_k||² (GaborOptions::normalize), because with eq. 3.14's (σ/k)^l alone the
// entry k = 1, l = 5 is 10^2-10^4 times the others and E degenerates to one number. On a
// corpus frame under a random rotation this takes median E(x, Rx) / median E(x, y) from 0.34
// (thesis scaling) to 0.08.
#pragma once

#include <array>
#include <complex>
#include <cstdint>
#include <span>
#include <vector>

#include "base/status.h"
#include "matcher/voxelize.h"

namespace mc::match {

struct GaborOptions {
  int beta = 11;       // side of the window in voxels, odd (thesis ch. 6: β = 11)
  double sigma = 0.0;  // kernel width in voxels; 0 means round(β / 1.5) = 7 (ch. 6)
  double s = 1.0;      // Gaussian window factor of eq. 3.13 (not given in the thesis)
  int k_max = 5;       // radial frequencies k = 1..k_max (ch. 6: 5)
  int l_max = 5;       // ranks l = 0..l_max (ch. 6: 5); Algorithm 2 needs β >= 2 l_max + 1
  // Divide A_{k,l} by the energy of the rank-l kernel, Σ ||∇^l G_k||², so that all
  // k_max x (l_max+1) entries weigh alike in E (eq. 3.17); false keeps eq. 3.14's (σ/k)^l,
  // under which the k = 1, l = l_max entry outweighs the rest by orders of magnitude.
  bool normalize = true;
  int threads = 1;     // worker threads; the result does not depend on it
};

// A_{k,l} of eq. 3.16 for every shell voxel of a grid.
struct Descriptors {
  int k_max = 0, l_max = 0;
  std::vector<uint32_t> voxels;  // grid index of each described voxel (the grid's shell)
  std::vector<float> spectra;    // per voxel: k_max rows of (l_max + 1) powers, row-major

  size_t size() const { return voxels.size(); }
  size_t width() const { return size_t(k_max) * size_t(l_max + 1); }
  std::span<const float> of(size_t i) const { return {spectra.data() + i * width(), width()}; }
};

// Fails with kInvalidArgument for bad options or a grid whose padding is thinner than
// l_max + β/2 + 1 voxels around the shell.
StatusOr<Descriptors> gabor_descriptors(const VoxelGrid& grid, const GaborOptions& options = {});

// E_{k,l}(x1, x2) = |A(x1) - A(x2)|_1 (eq. 3.17). Both spans have the same width.
double descriptor_distance(std::span<const float> a, std::span<const float> b);

// The rank-0 Gabor kernel G_s^0(r, k) of eq. 3.13 at distance r (voxels).
double gabor_kernel(double r, int k, double sigma, double s);

// --- Algorithm 2's building blocks, public for tests. ---

// The voxels within Chebyshev distance `depth` of a set of centre voxels (Algorithm 2's N³),
// in order of ascending distance.
struct VoxelBand {
  std::array<int, 3> dims{0, 0, 0};
  std::vector<uint32_t> voxels;       // grid index per slot
  std::vector<uint8_t> depth;         // distance of each slot to the nearest centre
  std::vector<uint32_t> depth_end;    // depth_end[d]: slots with depth <= d
  std::vector<int32_t> slot;          // grid index -> slot, or -1 outside the band
};

VoxelBand make_band(std::array<int, 3> dims, std::span<const uint32_t> centres, int depth);

// One step of eq. 3.15, ∇¹ : T_l -> T_{l+1} by Algorithm 2. `f` holds 2l+1 components per
// slot (m = -l..l) and must be valid on the slots of depth <= out_depth + 1; the result (2l+3
// components per slot) is computed on the slots of depth <= out_depth and is zero elsewhere.
// Neighbours outside the band count as zero.
std::vector<std::complex<float>> raise_rank(const VoxelBand& band,
                                            std::span<const std::complex<float>> f, int l,
                                            int out_depth, int threads = 1);

}  // namespace mc::match
