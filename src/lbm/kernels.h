// The fused pull-stream + collide sweep over flat SoA arrays (D3Q19, TRT with BGK as ω⁻ = ω⁺,
// Guo forcing). No branch on node type: the sweep visits compact runs of fluid nodes only.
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

// Post-collision populations dst(x) from src(x − c_i) for every node of the runs.
// stride: doubles per population array; offset[i]: flat-index offset of c_i.
void StreamCollide(const double *src, double *dst, std::size_t stride, const std::int64_t offset[19],
                   const FluidRun *runs, std::size_t nruns, const CollisionRates &rates);

// Bytes of memory traffic per node update the sweep is designed for: 19 loads + 19 stores of doubles.
constexpr double kBytesPerUpdate = 19 * 8 * 2;

}  // namespace lbfe::lbm
