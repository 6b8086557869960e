// Spherical Gabor descriptors (thesis §3.2, eqs. 3.3-3.17, Algorithm 2; [SRS+11], [AF09]).
// See gabor_descriptors.h for the method and the choices made where the thesis is silent.
#include "matcher/gabor_descriptors.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <thread>

#include "base/parallel.h"

namespace mc::match {
namespace {

using Complex = std::complex<float>;

Status validate(const VoxelGrid& g, const GaborOptions& o) {
  if (o.beta < 3 || o.beta % 2 == 0 || o.beta > 31)
    return invalid_argument("gabor: beta must be odd, 3..31");
  if (o.k_max < 1 || o.k_max > 16 || o.l_max < 0 || 2 * o.l_max + 1 > o.beta)
    return invalid_argument("gabor: need 1 <= k_max <= 16 and 0 <= l_max, 2 l_max + 1 <= beta");
  if (!(o.sigma >= 0.0) || !std::isfinite(o.sigma) || !(o.s > 0.0) || !std::isfinite(o.s))
    return invalid_argument("gabor: sigma must be >= 0 and s > 0, both finite");
  if (g.voxel_count() != size_t(g.dims[0]) * size_t(g.dims[1]) * size_t(g.dims[2]))
    return invalid_argument("gabor: grid dims do not match its alpha field");
  const int margin = o.l_max + o.beta / 2 + 1;
  for (uint32_t v : g.shell) {
    if (v >= g.voxel_count()) return invalid_argument("gabor: shell voxel outside the grid");
    const std::array<int, 3> c = g.coords(v);
    for (int a = 0; a < 3; ++a)
      if (c[size_t(a)] < margin || c[size_t(a)] >= g.dims[a] - margin)
        return invalid_argument("gabor: grid padding must be at least " +
                                std::to_string(margin) + " voxels around the shell");
  }
  return Status();
}

double sigma_of(const GaborOptions& o) {
  return o.sigma > 0.0 ? o.sigma : std::round(o.beta / 1.5);
}

// Taps of the window (cut to the inscribed ball) as grid index offsets, with the kernel
// values of every k interleaved: weights[tap * k_max + (k - 1)].
struct Kernel {
  std::vector<int64_t> offsets;
  std::vector<float> weights;
};

Kernel make_kernel(const VoxelGrid& g, const GaborOptions& o) {
  Kernel kern;
  const int h = o.beta / 2;
  const double radius = 0.5 * o.beta, sigma = sigma_of(o);
  const int64_t nx = g.dims[0], nxy = int64_t(g.dims[0]) * g.dims[1];
  for (int dz = -h; dz <= h; ++dz)
    for (int dy = -h; dy <= h; ++dy)
      for (int dx = -h; dx <= h; ++dx) {
        const double r = std::sqrt(double(dx * dx + dy * dy + dz * dz));
        if (r > radius) continue;
        kern.offsets.push_back(dx + nx * dy + nxy * dz);
        for (int k = 1; k <= o.k_max; ++k)
          kern.weights.push_back(float(gabor_kernel(r, k, sigma, o.s)));
      }
  return kern;
}

// a_k^0(x) = (F ⋆ G_s^0(k))(x) for every band slot and every k; out[slot * k_max + k - 1].
// The kernel is symmetric, so correlation and convolution agree.
std::vector<float> correlate(const VoxelGrid& g, const VoxelBand& band, const Kernel& kern,
                             int k_max, int threads) {
  std::vector<float> out(band.voxels.size() * size_t(k_max), 0.0f);
  const size_t taps = kern.offsets.size();
  parallel_ranges(band.voxels.size(), threads, [&](size_t b, size_t e) {
    float acc[16];
    for (size_t i = b; i < e; ++i) {
      std::fill(acc, acc + k_max, 0.0f);
      const float* base = g.alpha.data() + band.voxels[i];
      for (size_t t = 0; t < taps; ++t) {
        const float a = base[kern.offsets[t]];
        if (a == 0.0f) continue;
        const float* w = kern.weights.data() + t * size_t(k_max);
        for (int k = 0; k < k_max; ++k) acc[k] += a * w[k];
      }
      std::copy(acc, acc + k_max, out.begin() + long(i * size_t(k_max)));
    }
  });
  return out;
}

// Central difference of eq. 3.10 of component c between the +1 and -1 neighbours.
inline Complex diff(const Complex* plus, const Complex* minus, int c) {
  const Complex p = plus ? plus[c] : Complex(0.0f), q = minus ? minus[c] : Complex(0.0f);
  return 0.5f * (p - q);
}

// Algorithm 2 at one voxel: f^{l+1}_m from the 6 neighbours' f^l (null: zero).
void raise_at(const Complex* const nb[6], int l, Complex* out) {
  const Complex i_unit(0.0f, 1.0f);
  const float inv = 1.0f / float(l + 1);
  for (int m = -(l + 1); m <= l + 1; ++m) {
    Complex r(0.0f);
    if (std::abs(m + 1) <= l) {
      const int c = m + 1 + l;
      const float w = 0.5f * inv * std::sqrt(float((l - m) * (1 + l - m)));
      r += w * (diff(nb[0], nb[1], c) - i_unit * diff(nb[2], nb[3], c));
    }
    if (std::abs(m) <= l) {
      const float w = inv * std::sqrt(float((1 + l + m) * (1 + l - m)));
      r += w * diff(nb[4], nb[5], m + l);
    }
    if (std::abs(m - 1) <= l) {
      const int c = m - 1 + l;
      const float w = 0.5f * inv * std::sqrt(float((l + m) * (1 + l + m)));
      r -= w * (diff(nb[0], nb[1], c) + i_unit * diff(nb[2], nb[3], c));
    }
    out[m + l + 1] = r;
  }
}

// Writes scale * ||f^l||² of every depth-0 slot into the spectra (eq. 3.16).
void accumulate_power(const VoxelBand& band, std::span<const Complex> f, int l, int k,
                      double scale, Descriptors& d) {
  const size_t comps = size_t(2 * l + 1);
  for (size_t i = 0; i < band.depth_end[0]; ++i) {
    double p = 0.0;
    for (size_t c = 0; c < comps; ++c) p += std::norm(f[i * comps + c]);
    d.spectra[i * d.width() + size_t(k - 1) * size_t(d.l_max + 1) + size_t(l)] = float(scale * p);
  }
}

// Σ_x ||∇^l G_k(x)||², the energy of the rank-l kernel (the response to unit white noise),
// per (k, l), from the same discrete operators as the descriptors.
std::vector<double> kernel_energy(const GaborOptions& o) {
  const int reach = o.beta / 2 + 2 * o.l_max + 1, side = 2 * reach + 1;
  const std::array<int, 3> dims{side, side, side};
  const uint32_t centre = uint32_t(reach + side * (reach + side * reach));
  const VoxelBand band = make_band(dims, std::span<const uint32_t>(&centre, 1), reach);
  const double radius = 0.5 * o.beta, sigma = sigma_of(o);
  std::vector<double> energy(size_t(o.k_max) * size_t(o.l_max + 1), 0.0);
  for (int k = 1; k <= o.k_max; ++k) {
    std::vector<Complex> f(band.voxels.size());
    for (size_t i = 0; i < f.size(); ++i) {
      const int v = int(band.voxels[i]);
      const int dx = v % side - reach, dy = (v / side) % side - reach, dz = v / (side * side) - reach;
      const double r = std::sqrt(double(dx * dx + dy * dy + dz * dz));
      f[i] = r > radius ? 0.0f : float(gabor_kernel(r, k, sigma, o.s));
    }
    for (int l = 0; l <= o.l_max; ++l) {
      if (l > 0) f = raise_rank(band, f, l - 1, reach - l);
      double e = 0.0;
      for (const Complex& c : f) e += std::norm(c);
      energy[size_t(k - 1) * size_t(o.l_max + 1) + size_t(l)] = e;
    }
  }
  return energy;
}

}  // namespace

double gabor_kernel(double r, int k, double sigma, double s) {
  const double x = k * r / sigma;
  const double j0 = std::abs(x) < 1e-8 ? 1.0 : std::sin(x) / x;
  return j0 * std::exp(-r * r / (s * sigma * sigma));
}

VoxelBand make_band(std::array<int, 3> dims, std::span<const uint32_t> centres, int depth) {
  VoxelBand b;
  b.dims = dims;
  const size_t n = size_t(dims[0]) * size_t(dims[1]) * size_t(dims[2]);
  b.slot.assign(n, -1);
  for (uint32_t v : centres)
    if (v < n && b.slot[v] < 0) {
      b.slot[v] = int32_t(b.voxels.size());
      b.voxels.push_back(v);
      b.depth.push_back(0);
    }
  b.depth_end.push_back(uint32_t(b.voxels.size()));
  size_t frontier = 0;
  for (int d = 1; d <= depth; ++d) {
    const size_t end = b.voxels.size();
    for (size_t i = frontier; i < end; ++i) {
      const size_t v = b.voxels[i];
      const int x = int(v % size_t(dims[0])), y = int((v / size_t(dims[0])) % size_t(dims[1]));
      const int z = int(v / (size_t(dims[0]) * size_t(dims[1])));
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int X = x + dx, Y = y + dy, Z = z + dz;
            if (X < 0 || Y < 0 || Z < 0 || X >= dims[0] || Y >= dims[1] || Z >= dims[2]) continue;
            const size_t w = size_t(X) + size_t(dims[0]) * (size_t(Y) + size_t(dims[1]) * size_t(Z));
            if (b.slot[w] >= 0) continue;
            b.slot[w] = int32_t(b.voxels.size());
            b.voxels.push_back(uint32_t(w));
            b.depth.push_back(uint8_t(d));
          }
    }
    frontier = end;
    b.depth_end.push_back(uint32_t(b.voxels.size()));
  }
  return b;
}

std::vector<Complex> raise_rank(const VoxelBand& band, std::span<const Complex> f, int l,
                                int out_depth, int threads) {
  const size_t in_c = size_t(2 * l + 1), out_c = size_t(2 * l + 3);
  std::vector<Complex> out(band.voxels.size() * out_c, Complex(0.0f));
  const int d = std::clamp(out_depth, 0, int(band.depth_end.size()) - 1);
  const int64_t nx = band.dims[0], ny = band.dims[1], nz = band.dims[2];
  const int64_t step[3] = {1, nx, nx * ny};
  parallel_ranges(band.depth_end[size_t(d)], threads, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      const int64_t v = band.voxels[i];
      const int64_t c[3] = {v % nx, (v / nx) % ny, v / (nx * ny)};
      const Complex* nb[6];
      for (int a = 0; a < 3; ++a)
        for (int sgn = 0; sgn < 2; ++sgn) {
          const int64_t delta = sgn == 0 ? 1 : -1;
          const int64_t q = c[a] + delta;
          const int64_t lim = a == 0 ? nx : (a == 1 ? ny : nz);
          const int32_t s = (q < 0 || q >= lim) ? -1 : band.slot[size_t(v + delta * step[a])];
          nb[2 * a + sgn] = s < 0 ? nullptr : f.data() + size_t(s) * in_c;
        }
      raise_at(nb, l, out.data() + i * out_c);
    }
  });
  return out;
}

double descriptor_distance(std::span<const float> a, std::span<const float> b) {
  double e = 0.0;
  const size_t n = std::min(a.size(), b.size());
  for (size_t i = 0; i < n; ++i) e += std::abs(double(a[i]) - double(b[i]));
  return e;
}

namespace {

StatusOr<Descriptors> descriptors_unguarded(const VoxelGrid& grid, const GaborOptions& options) {
  MC_RETURN_IF_ERROR(validate(grid, options));
  Descriptors d;
  d.k_max = options.k_max;
  d.l_max = options.l_max;
  d.voxels = grid.shell;
  d.spectra.assign(d.voxels.size() * d.width(), 0.0f);
  if (d.voxels.empty()) return d;
  const VoxelBand band = make_band(grid.dims, grid.shell, options.l_max);
  const Kernel kern = make_kernel(grid, options);
  const std::vector<float> a0 = correlate(grid, band, kern, options.k_max, options.threads);
  const double sigma = sigma_of(options);
  const std::vector<double> energy = kernel_energy(options);
  for (int k = 1; k <= options.k_max; ++k) {
    std::vector<Complex> f(band.voxels.size());
    for (size_t i = 0; i < f.size(); ++i) f[i] = a0[i * size_t(options.k_max) + size_t(k - 1)];
    for (int l = 0; l <= options.l_max; ++l) {
      if (l > 0) f = raise_rank(band, f, l - 1, options.l_max - l, options.threads);
      // Eq. 3.14's (σ/k)^l, squared in the power; with kernel normalisation it cancels.
      double scale = std::pow(sigma / k, 2.0 * l);
      if (options.normalize) scale = 1.0 / energy[size_t(k - 1) * size_t(options.l_max + 1) + l];
      accumulate_power(band, f, l, k, scale, d);
    }
  }
  return d;
}

}  // namespace

StatusOr<Descriptors> gabor_descriptors(const VoxelGrid& grid, const GaborOptions& options) {
  try {
    return descriptors_unguarded(grid, options);
  } catch (const std::bad_alloc&) {
    return limit_exceeded("gabor: out of memory");
  } catch (const std::exception& e) {
    return internal_error(std::string("gabor: ") + e.what());
  }
}

}  // namespace mc::match
