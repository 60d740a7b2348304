// LBM kernel benchmark: a fully periodic box of fluid, a fixed number of steps, and a STREAM triad
// (a[i] = b[i] + s c[i] over arrays far larger than the caches) measured in the same run on every
// rank at once, so the figure roofline_fraction = mlups × bytes_per_update / triad bandwidth is a
// ratio that holds on any machine. bytes_per_update is the kernel's traffic model: 19 loads and
// 19 stores of doubles per node (304 B; the in-place AA sweep stores into lines it has just read).
// On a shared machine both measurements swing, so each is taken several times and the best is the
// figure, as STREAM itself reports: the steps run in -blocks timed blocks (mlups from the fastest,
// mlups_median beside it), and the triad runs before and after them.
//   lbfe -scene bench-lbm -n 128 -steps 100
// Units: none. The figures are node updates per second and their ratio to the machine's bandwidth,
// which no physical scale changes (the kernel does the same work per node whatever dx, dt and the
// fluid are), so the scene takes no SI inputs: the physical-input options of the other scenes are
// refused by name rather than ignored (README, Units).
#include <algorithm>
#include <cmath>
#include <ctime>
#include <string>
#include <vector>

#include "core/options.h"
#include "core/timers.h"
#include "lbm/lattice.h"
#include "scenes/scene.h"

namespace lbfe {

namespace {

double CpuSeconds() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

// STREAM triad bandwidth (bytes/s, summed over ranks) counted as STREAM does: 24 B per element.
PetscErrorCode TriadBandwidth(MPI_Comm comm, std::size_t elements, int repeats, double *bandwidth) {
  PetscFunctionBeginUser;
  std::vector<double> a(elements, 0.0), b(elements, 1.0), c(elements, 2.0);
  const double s = 3.0;
  double best = 1e300;
  for (int r = 0; r < repeats; ++r) {
    PetscCallMPI(MPI_Barrier(comm));
    const double t0 = MPI_Wtime();
    double *__restrict pa = a.data();
    const double *__restrict pb = b.data(), *__restrict pc = c.data();
    for (std::size_t i = 0; i < elements; ++i) pa[i] = pb[i] + s * pc[i];
    double t = MPI_Wtime() - t0, tmax;
    PetscCallMPI(MPI_Allreduce(&t, &tmax, 1, MPI_DOUBLE, MPI_MAX, comm));
    best = std::min(best, tmax);
  }
  PetscCheck(a[elements / 2] == 7.0, comm, PETSC_ERR_PLIB, "STREAM triad gave a wrong result");
  PetscMPIInt size;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  *bandwidth = 24.0 * (double)elements * size / best;
  PetscFunctionReturn(0);
}

}  // namespace

class BenchLbmScene : public Scene {
 public:
  PetscErrorCode ReadOptions(RunContext &ctx) override {
    PetscFunctionBeginUser;
    OptionsBlock opts(ctx.comm, "bench-lbm: kernel throughput against the STREAM triad", &ctx.summary.Options());
    PetscCall(opts.Begin());
    PetscCall(opts.Int("-n", "nodes per axis of the periodic box", &n_, 4));
    PetscCall(opts.Int("-steps", "timed steps (after 6 warm-up steps)", &steps_, 1));
    PetscCall(opts.Int("-blocks", "timed blocks the steps are split into (mlups: the fastest block)", &blocks_, 1));
    PetscCall(opts.Real("-triad_mb", "megabytes per STREAM array on each rank", &triad_mb_, 1.0));
    PetscCall(lbm::ReadFluidOptions(opts, &params_));
    PetscCall(opts.End());
    for (const char *name : kPhysicalOptions) {
      PetscBool given;
      PetscCall(PetscOptionsHasName(nullptr, nullptr, name, &given));
      if (given) physical_given_ += std::string(physical_given_.empty() ? "" : ", ") + name;
    }
    PetscCheck(blocks_ <= steps_, ctx.comm, PETSC_ERR_ARG_OUTOFRANGE,
               "-blocks %" PetscInt_FMT " exceeds -steps %" PetscInt_FMT ": give at least one step per block", blocks_,
               steps_);
    PetscFunctionReturn(0);
  }

  PetscErrorCode Run(RunContext &ctx) override {
    PetscFunctionBeginUser;
    lbm::LatticeFluid lf;
    const PetscInt n[3] = {n_, n_, n_};
    const bool periodic[3] = {true, true, true};
    PetscCheck(physical_given_.empty(), ctx.comm, PETSC_ERR_ARG_WRONG,
               "bench-lbm measures the kernel's node updates per second, which no physical unit changes: it takes no "
               "SI inputs (%s given); drop them (the box size is -n, the fluid -lbm_tau)",
               physical_given_.c_str());
    params_.check_interval = 0;
    {
      ScopedTimer t(ctx.timers, Module::Setup);
      PetscCall(lf.Setup(ctx.comm, n, periodic, params_));
      const double u0[3] = {0.01, 0.005, 0.0};
      PetscCall(lf.Initialise(1.0, u0));
    }
    PetscCall(ctx.CheckOptionsUsed());
    const std::size_t triad_elements = (std::size_t)(triad_mb_ * 1e6 / 8);
    double bandwidth_before, bandwidth_after;
    PetscCall(TriadBandwidth(ctx.comm, triad_elements, 10, &bandwidth_before));
    double seconds = 0.0, cpu = 0.0;
    std::vector<double> block_mlups;
    const double cells = (double)n_ * n_ * n_;
    {
      ScopedTimer t(ctx.timers, Module::LBM);
      for (int s = 0; s < 6; ++s) PetscCall(lf.Step());  // even: the blocks start in the same AA layout
      for (PetscInt b = 0; b < blocks_; ++b) {
        const PetscInt steps = steps_ / blocks_ + (b < steps_ % blocks_ ? 1 : 0);
        PetscCallMPI(MPI_Barrier(ctx.comm));
        const double t0 = MPI_Wtime(), c0 = CpuSeconds();
        for (PetscInt s = 0; s < steps; ++s) PetscCall(lf.Step());
        cpu += CpuSeconds() - c0;
        PetscCallMPI(MPI_Barrier(ctx.comm));
        const double dt = MPI_Wtime() - t0;
        seconds += dt;
        block_mlups.push_back(cells * steps / dt / 1e6);
      }
    }
    PetscCall(lf.CheckStability());
    PetscCall(TriadBandwidth(ctx.comm, triad_elements, 10, &bandwidth_after));
    const double bandwidth = std::max(bandwidth_before, bandwidth_after);
    std::sort(block_mlups.begin(), block_mlups.end());
    const double mlups = block_mlups.back();
    const std::size_t nb = block_mlups.size();
    const double median = nb % 2 ? block_mlups[nb / 2] : 0.5 * (block_mlups[nb / 2 - 1] + block_mlups[nb / 2]);
    const double bytes = lbm::kBytesPerUpdate;
    std::size_t mem = lf.MemoryBytes(), total;
    PetscCallMPI(MPI_Allreduce(&mem, &total, 1, MPI_UNSIGNED_LONG, MPI_SUM, ctx.comm));
    ctx.summary.Figure("mlups", mlups);
    ctx.summary.Figure("mlups_median", median);
    ctx.summary.Figure("mlups_mean", cells * steps_ / seconds / 1e6);
    ctx.summary.Figure("triad_before_gbs", bandwidth_before / 1e9);
    ctx.summary.Figure("triad_after_gbs", bandwidth_after / 1e9);
    ctx.summary.Figure("bytes_per_update", bytes);
    ctx.summary.Figure("triad_bandwidth_gbs", bandwidth / 1e9);
    ctx.summary.Figure("roofline_mlups", bandwidth / bytes / 1e6);
    ctx.summary.Figure("roofline_fraction", mlups * 1e6 * bytes / bandwidth);
    ctx.summary.Figure("roofline_fraction_median", median * 1e6 * bytes / bandwidth);
    ctx.summary.Figure("memory_bytes_per_cell", (double)total / cells);
    ctx.summary.Figure("seconds", seconds);
    // On a shared machine the wall clock includes time other processes held the cores; the CPU
    // time of the slowest rank shows what the kernel does while it runs.
    double cpu_max;
    PetscCallMPI(MPI_Allreduce(&cpu, &cpu_max, 1, MPI_DOUBLE, MPI_MAX, ctx.comm));
    ctx.summary.Figure("cpu_seconds", cpu_max);
    ctx.summary.Figure("mlups_cpu_time", cells * steps_ / cpu_max / 1e6);
    PetscFunctionReturn(0);
  }

 private:
  // The other scenes' SI inputs (scenes/physical_inputs.h), refused here.
  static constexpr const char *kPhysicalOptions[] = {"-fluid_viscosity_pa_s", "-fluid_density_kg_m3", "-diameter_m",
                                                     "-velocity_m_s", "-pressure_gradient_pa_m"};
  std::string physical_given_;
  PetscInt n_ = 64, steps_ = 60, blocks_ = 6;
  double triad_mb_ = 400.0;
  lbm::FluidParams params_;
};

LBFE_REGISTER_SCENE(BenchLbmScene, "bench-lbm",
                    "LBM kernel MLUPS in a periodic box, as a fraction of the STREAM triad");

}  // namespace lbfe
