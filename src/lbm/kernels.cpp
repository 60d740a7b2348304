#include "lbm/kernels.h"

#include <emmintrin.h>

#include <algorithm>

#include "lbm/d3q19.h"

namespace lbfe::lbm {

namespace {

constexpr int kChunk = 8;  // nodes per chunk: the loops over a chunk vectorise over local arrays

// Stores a chunk row; a full, 16-byte aligned chunk goes out with non-temporal stores, which skip
// the read-for-ownership of dst and keep the sweep at 19 loads + 19 stores per node.
inline void StoreRow(double *dst, const double *v, int n) {
  if (n == kChunk && (reinterpret_cast<std::uintptr_t>(dst) & 15) == 0) {
    for (int l = 0; l < kChunk; l += 2) _mm_stream_pd(dst + l, _mm_loadu_pd(v + l));
  } else {
    for (int l = 0; l < n; ++l) dst[l] = v[l];
  }
}

// TRT collision with Guo forcing (Guo, Zheng & Shi 2002; Ginzburg 2008), pairwise over the
// opposite directions (a, a+1):
//   f_a* = f_a − ω⁺(f_a⁺ − f_a^{eq+}) − ω⁻(f_a⁻ − f_a^{eq−}) + (1 − ω⁺/2) S_a⁺ + (1 − ω⁻/2) S_a⁻
// with S_a = w_a [3 (c_a − u)·F + 9 (c_a·u)(c_a·F)] split into even and odd parts, u = (Σ f c + F/2)/ρ.
template <bool kForce>
inline void CollideChunk(double f[kQ][kChunk], int n, const CollisionRates &r) {
  const double wp = r.omega_plus, wm = r.omega_minus;
  const double sp = 1.0 - 0.5 * wp, sm = 1.0 - 0.5 * wm;
  const double Fx = r.force[0], Fy = r.force[1], Fz = r.force[2];
  double rho[kChunk], ux[kChunk], uy[kChunk], uz[kChunk], uu[kChunk], uF[kChunk];
  for (int l = 0; l < kChunk; ++l) {
    double s = 0, jx = 0, jy = 0, jz = 0;
    for (int q = 0; q < kQ; ++q) {
      s += f[q][l];
      jx += kC[q][0] * f[q][l];
      jy += kC[q][1] * f[q][l];
      jz += kC[q][2] * f[q][l];
    }
    rho[l] = s;
    const double inv = 1.0 / s;
    ux[l] = (jx + (kForce ? 0.5 * Fx : 0.0)) * inv;
    uy[l] = (jy + (kForce ? 0.5 * Fy : 0.0)) * inv;
    uz[l] = (jz + (kForce ? 0.5 * Fz : 0.0)) * inv;
    uu[l] = ux[l] * ux[l] + uy[l] * uy[l] + uz[l] * uz[l];
    uF[l] = kForce ? ux[l] * Fx + uy[l] * Fy + uz[l] * Fz : 0.0;
  }
  for (int l = 0; l < kChunk; ++l) {
    const double feq0 = kW[0] * rho[l] * (1.0 - 1.5 * uu[l]);
    f[0][l] += -wp * (f[0][l] - feq0) + (kForce ? sp * kW[0] * (-3.0 * uF[l]) : 0.0);
  }
  for (int a = 1; a < kQ; a += 2) {
    const double w = kW[a];
    const double cx = kC[a][0], cy = kC[a][1], cz = kC[a][2];
    const double cF = cx * Fx + cy * Fy + cz * Fz;
    for (int l = 0; l < kChunk; ++l) {
      const double cu = cx * ux[l] + cy * uy[l] + cz * uz[l];
      const double eqp = w * rho[l] * (1.0 + 4.5 * cu * cu - 1.5 * uu[l]);
      const double eqm = w * rho[l] * 3.0 * cu;
      const double fa = f[a][l], fb = f[a + 1][l];
      const double fp = 0.5 * (fa + fb), fm = 0.5 * (fa - fb);
      double dp = -wp * (fp - eqp), dm = -wm * (fm - eqm);
      if (kForce) {
        dp += sp * w * (9.0 * cu * cF - 3.0 * uF[l]);
        dm += sm * w * 3.0 * cF;
      }
      f[a][l] = fa + dp + dm;
      f[a + 1][l] = fb + dp - dm;
    }
  }
  (void)n;
}

template <bool kForce>
void Sweep(const double *src, double *dst, std::size_t stride, const std::int64_t offset[kQ], const FluidRun *runs,
           std::size_t nruns, const CollisionRates &rates) {
  alignas(64) double f[kQ][kChunk];
  for (std::size_t r = 0; r < nruns; ++r) {
    const std::int64_t base = runs[r].base;
    const std::int64_t len = runs[r].length;
    std::int64_t i = 0;
    while (i < len) {
      // Chunks end on 16-byte boundaries of dst, so full chunks can use streaming stores.
      std::int64_t n = kChunk;
      const std::int64_t a = (base + i) & 1;
      if (a && i == 0) n = 1;
      n = std::min<std::int64_t>(n, len - i);
      const std::int64_t at = base + i;
      for (int q = 0; q < kQ; ++q) {
        const double *s = src + q * stride + at - offset[q];
        for (int l = 0; l < n; ++l) f[q][l] = s[l];
        for (int l = (int)n; l < kChunk; ++l) f[q][l] = f[q][0];
      }
      CollideChunk<kForce>(f, (int)n, rates);
      for (int q = 0; q < kQ; ++q) StoreRow(dst + q * stride + at, f[q], (int)n);
      i += n;
    }
  }
  _mm_sfence();
}

}  // namespace

void StreamCollide(const double *src, double *dst, std::size_t stride, const std::int64_t offset[kQ],
                   const FluidRun *runs, std::size_t nruns, const CollisionRates &rates) {
  const bool forced = rates.force[0] != 0.0 || rates.force[1] != 0.0 || rates.force[2] != 0.0;
  if (forced)
    Sweep<true>(src, dst, stride, offset, runs, nruns, rates);
  else
    Sweep<false>(src, dst, stride, offset, runs, nruns, rates);
}

}  // namespace lbfe::lbm
