// The fused stream + collide sweep over one flat SoA array, in place with the AA pattern (Bailey,
// Myre, Walsh, Lilja & Saar 2009), D3Q19, TRT with BGK as ω⁻ = ω⁺, Guo forcing. No branch on node
// type: the sweep visits compact runs of fluid nodes only.
//
// Two sweeps alternate; f_i*(x) is the post-collision population of node x along c_i and ī the
// opposite direction:
//   even: reads f_i(x) from slot i at x,         writes f_i*(x) to slot ī at x
//   odd:  reads f_i(x) from slot ī at x − c_i,   writes f_i*(x) to slot i at x + c_i
// After an even sweep f_i*(x) lies in slot ī at x ("swapped" layout); after an odd sweep in slot i at
// x + c_i, i.e. already streamed ("natural" layout). Each sweep touches each line once, reading and
// writing it, so a node update moves 19 loads + 19 stores of doubles with no write-allocate and
// 19 streams instead of the 38 of a two-array pull (measured 1.5–2x faster on 1 core here).
#pragma once

#include <cstddef>
#include <cstdint>

namespace lbfe::lbm {

// A contiguous x-run of fluid nodes: local flat index of the first node, and its length.
struct FluidRun {
  std::int64_t base;
  std::int32_t length;
};

struct CollisionRates {
  double omega_plus;   // 1/τ⁺ (ν = (τ⁺ − 1/2)/3)
  double omega_minus;  // 1/τ⁻ (= ω⁺ for BGK)
  double force[3];     // body force density
};

// One even (odd = false) or odd sweep over every node of the runs.
// stride: doubles per population slot; offset[i]: flat-index offset of c_i.
void StreamCollideAA(double *f, std::size_t stride, const std::int64_t offset[19], const FluidRun *runs,
                     std::size_t nruns, const CollisionRates &rates, bool odd);

// Bytes of memory traffic per node update: 19 loads + 19 stores of doubles.
constexpr double kBytesPerUpdate = 19 * 8 * 2;

}  // namespace lbfe::lbm
