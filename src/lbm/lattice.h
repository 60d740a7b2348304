// LatticeFluid: D3Q19 lattice Boltzmann fluid on a 3-D PETSc DMDA (BGK or TRT, Guo body force,
// half-way bounce-back on static solids and walls, moving-wall links for coupling, a periodic
// pressure jump for pressure-driven flow), with its stability checks and field output.
//
// Storage: one SoA array of populations over the owned block plus one halo layer, updated in place
// by alternating AA sweeps (kernels.h), so f_i*(x) lies in slot ī at x after an even step and in slot
// i at x + c_i after an odd one (Post()). A step is a halo exchange of only the populations that cross
// each face (before an odd sweep the halo pulls the neighbours' outgoing populations; before an even
// one it pushes what the odd sweep wrote there back to their owners), bounce-back on the compact link
// lists (written where the next sweep reads), then one fused stream + collide sweep over compact runs
// of fluid nodes. The node convention is that of
// src/geometry/shapes.h: node (i,j,k) at (i+1/2, j+1/2, k+1/2); walls of a walled axis lie at 0 and n.
#pragma once

#include <petscdmda.h>

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/options.h"
#include "geometry/shapes.h"
#include "lbm/d3q19.h"
#include "lbm/kernels.h"
#include "lbm/moving_boundary.h"

namespace lbfe {
class StructuredFieldWriter;
}

namespace lbfe::lbm {

enum class Collision { BGK, TRT };
// Static-solid and moving links: half-way bounce-back (wall mid-link), or the linear interpolated
// bounce-back of Bouzidi, Firdaouss & Lallemand (2001) with the wall distance q (of the analytic shape,
// or of the moving surface's crossing; moving_boundary.h).
enum class StaticBoundary { HalfWay, Interpolated };

struct FluidParams {
  Collision collision = Collision::TRT;
  double tau = 1.0;               // sets ν = (τ − 1/2)/3 (τ⁺ for TRT)
  double trt_magic = 3.0 / 16.0;  // Λ = (τ⁺ − 1/2)(τ⁻ − 1/2)
  StaticBoundary boundary = StaticBoundary::HalfWay;
  double rho0 = 1.0;
  std::array<double, 3> force{0, 0, 0};  // body force density (lattice units), Guo forcing
  int pressure_axis = -1;                // periodic axis with a density jump, −1: none
  double pressure_drop = 0.0;            // ρ_in − ρ_out across that axis (p = ρ c_s²)
  PetscInt check_interval = 100;         // stability check every N steps (0: only when asked)
  // Put back, every step, the fluid mass the boundaries changed (interpolated and moving links, and
  // covered and uncovered nodes by their density's difference from ρ₀): spread evenly over every
  // fluid node's rest population (no momentum, no density gradient; one more collective per step).
  // Then the fluid mass plus ρ₀ per covered node stays constant. Off: it drifts slowly
  // (MassChange() still reports it).
  bool conserve_mass = false;
  // Ranks along each axis in the block decomposition; PETSC_DECIDE (-1): PETSc chooses. Used by
  // Setup when it is given no process grid.
  std::array<PetscInt, 3> processors{PETSC_DECIDE, PETSC_DECIDE, PETSC_DECIDE};
  // Velocity of the walls of a walled axis, [axis][0: the wall at 0, 1: the wall at n] (lattice
  // units; zero: at rest). Their links bounce back with the moving-wall term 2 w_b ρ₀ (c_b·u_w)/c_s²
  // (Ladd 1994), e.g. the two walls of a plane Couette (simple shear) flow. A halo node beyond two
  // walled axes (an edge) takes the wall of the first of them.
  std::array<std::array<std::array<double, 3>, 2>, 3> wall_velocity{};

  double Viscosity() const { return (tau - 0.5) / 3.0; }
};

// Reads -lbm_collision, -lbm_tau, -lbm_trt_magic, -lbm_boundary, -lbm_conserve_mass,
// -lbm_check_interval and -lbm_processors_x/y/z into *p.
PetscErrorCode ReadFluidOptions(OptionsBlock &opts, FluidParams *p);

// Node types (the node_type output field).
enum NodeType : std::uint8_t { kFluid = 0, kSolid = 1, kWall = 2, kCovered = 3 };

class LatticeFluid {
 public:
  LatticeFluid() = default;
  ~LatticeFluid();
  LatticeFluid(const LatticeFluid &) = delete;
  LatticeFluid &operator=(const LatticeFluid &) = delete;

  // n nodes per axis; periodic or walled per axis; procs: process grid (PETSC_DECIDE entries, or null
  // for params.processors). A grid that does not fit the communicator or the lattice is an error
  // naming the fix.
  PetscErrorCode Setup(MPI_Comm comm, const PetscInt n[3], const bool periodic[3], const FluidParams &params,
                       const PetscInt procs[3] = nullptr);
  // Static solids: body id (>= 0) of the node at global (i, j, k), or −1 for fluid. Rebuilds the
  // node types, the fluid runs and the bounce-back links. Periodic axes wrap the indices given.
  // The wall distance q of each link (interpolated boundary only) comes from `wall_fraction`
  // (fluid node, direction) when given, else q = 1/2.
  using SolidFunction = std::function<int(PetscInt i, PetscInt j, PetscInt k)>;
  using WallFraction = std::function<double(PetscInt i, PetscInt j, PetscInt k, int dir)>;
  PetscErrorCode SetSolid(const SolidFunction &body_at, int nbodies, const WallFraction &wall_fraction = nullptr);
  // From analytic shapes: q by bisection of Assembly::Contains along each cut link.
  PetscErrorCode SetSolid(const geom::Assembly &assembly);
  // f = f^eq(ρ, u) on every node.
  PetscErrorCode Initialise(double rho, const double u[3]);
  // f_i = f_i^eq(ρ, u(i, j, k)) on every node, u given per node (global indices), e.g. a shear
  // profile. Halo entries take the node they stream from (periodic axes wrap, walled axes clamp).
  using VelocityField = std::function<std::array<double, 3>(PetscInt i, PetscInt j, PetscInt k)>;
  PetscErrorCode Initialise(double rho, const VelocityField &u_at);
  void SetForce(const std::array<double, 3> &force) { params_.force = force; }

  // One time step; runs the stability check every check_interval steps (collective).
  PetscErrorCode Step();
  // Collective: errors naming step, cell, τ and Mach number on NaN/Inf, ρ out of [ρ₀/2, 3ρ₀/2] or |u| > 0.3.
  PetscErrorCode CheckStability() const;
  // Rank-0 warnings for τ < 0.55 with BGK and for an expected Mach number above 0.1.
  PetscErrorCode WarnParameters(double expected_velocity) const;

  // --- observables (collective) ---
  // Σ u over all nodes (solid = 0) / node count: the superficial velocity of a periodic cell.
  PetscErrorCode MeanVelocity(double u[3]) const;
  // Σ ρu over all nodes / node count (superficial momentum), and the mean fluid density. The
  // interpolated boundary does not conserve mass exactly; ρu stays steady while ρ drifts slowly.
  PetscErrorCode MeanMomentum(double j[3], double *rho_mean) const;
  // Σ u over fluid nodes / fluid node count.
  PetscErrorCode MeanFluidVelocity(double u[3]) const;
  PetscErrorCode FluidNodeCount(PetscInt *count) const;
  // Momentum-exchange force on static body `body` during the last step, and its torque about `centre`.
  PetscErrorCode BodyForce(int body, double F[3]) const;
  PetscErrorCode BodyTorque(int body, const double centre[3], double T[3]) const;

  // --- node access (owned nodes, global indices; rank-local) ---
  bool Owns(PetscInt i, PetscInt j, PetscInt k) const;
  NodeType TypeAt(PetscInt i, PetscInt j, PetscInt k) const;
  // ρ and u of an owned node from its post-collision populations (u = (Σ f* c − F/2)/ρ, Guo).
  void Macroscopic(PetscInt i, PetscInt j, PetscInt k, double *rho, double u[3]) const;
  void Populations(PetscInt i, PetscInt j, PetscInt k, double f[kQ]) const;

  // --- the moving-boundary hook (moving_boundary.h) ---
  // Rank-local (no communication; each rank passes the links of the fluid nodes it owns, possibly
  // none). Kept until replaced.
  PetscErrorCode SetMovingLinks(const std::vector<CutLink> &links);
  // A new velocity u of the wall of walled axis `axis` at 0 (side 0) or at n (side 1), as
  // FluidParams::wall_velocity, between steps. A component along the axis is transpiration: the
  // wall stays where it is and the fluid at it takes the velocity, the small-displacement form of a
  // wall moving along its normal (e.g. an impermeable plate); the mass it brings in is the flux
  // through the moving boundary, which conserve_mass does not put back. Rank-local; call on every
  // rank. O(static links).
  void SetWallVelocity(int axis, int side, const std::array<double, 3> &u);
  // Rank-local: new wall velocities for the links of the last SetMovingLinks call (same order and
  // count), without rebuilding the list — for a step whose cut links are those of the step before.
  // Only the component along the link enters the bounce-back, so each link takes the scalar
  // c_b·u_b (lattice units).
  // `q` (interpolated boundary only; null: keep them): new crossing fractions, same order.
  PetscErrorCode SetMovingLinkWallSpeeds(const std::vector<double> &c_dot_u, const std::vector<double> *q = nullptr);
  // The same without the copy: the c_b·u_b of the MovingLinkCount() links of the last SetMovingLinks
  // (same order), written in place between steps.
  std::size_t MovingLinkCount() const { return moving_.size(); }
  double *MovingLinkWallSpeedData() { return moving_cu_.data(); }
  // Interpolated boundary: new crossing fractions for some of those links only, q[m] for link
  // which[m] (the others keep theirs).
  PetscErrorCode SetMovingLinkFractions(const std::vector<std::int32_t> &which, const std::vector<double> &q);
  // Momentum each moving link gave the solid during the last Step(), in SetMovingLinks order: the
  // force is F_b = s_b c_b, s_b = 2 f_b* − 2 w_b ρ₀ (c_b·u_b)/c_s² (one scalar per link).
  const std::vector<double> &MovingLinkMomenta() const { return moving_momentum_; }
  // Mass each moving link took from the fluid in the last Step(), d_b = f_b* − f_b̄ (same order): the
  // Galilean-invariant force is s_b c_b − d_b u_b (Wen et al. 2014).
  const std::vector<double> &MovingLinkMassFluxes() const { return moving_mass_; }
  // Rank-local: the fluid mass the boundaries added (negative: removed) in the last Step(): its links,
  // and the nodes covered and uncovered just before it (each counted by its ρ − ρ₀: the fluid mass
  // plus ρ₀ per covered node is the conserved sum). With conserve_mass that Step() took it back
  // out again, so the fluid mass stays constant. Covering and uncovering after the Step() count
  // towards the next one (PendingMassChange()).
  double MassChange() const { return mass_change_; }
  double PendingMassChange() const { return mass_pending_; }
  // Forgets the mass changes so far (after setting up the start state, e.g. covering a body).
  void ClearMassChange() { mass_pending_ = mass_change_ = 0; }
  // Collective: Σ ρ over the fluid nodes.
  PetscErrorCode FluidMass(double *mass) const;
  // The same as force vectors s_b c_b (assembled on each call).
  std::vector<std::array<double, 3>> MovingLinkForces() const;
  // Rank-local, O(1): the node's static links are dropped in one pass before the next use of the
  // link list, so covering N nodes costs O(N + links), not O(N × links).
  PetscErrorCode CoverNode(const std::array<PetscInt, 3> &ijk, double momentum[3]);
  // momenta[m] = what CoverNode returns for nodes[m]; the same result as node-by-node calls.
  PetscErrorCode CoverNodes(const std::vector<std::array<PetscInt, 3>> &nodes,
                            std::vector<std::array<double, 3>> *momenta);
  // Rank-local: ρ̄ counts only the fluid neighbours this rank owns, so it depends on the
  // decomposition next to a rank boundary. UncoverNodes is the decomposition-independent form.
  PetscErrorCode UncoverNode(const std::array<PetscInt, 3> &ijk, const double u_s[3], double *rho_bar);
  // Collective (every rank, possibly with an empty list): one density-halo exchange, then every node
  // starts at f^eq(ρ̄, u_s[m]), ρ̄ (rho_bar[m]) the mean density of its fluid neighbours on any rank
  // (periodic images included) as they were before the call; nodes of the same batch do not count,
  // so the result is independent of the order of the list and of the decomposition.
  // With `refill_dir` (one direction per node, e.g. the surface normal into the fluid) the node also
  // takes the non-equilibrium part f_i* − f_i^eq of its owned fluid neighbour x + c_k, c_k the link
  // direction closest to it (none: equilibrium only; it reads owned neighbours only, so next to a
  // rank face the choice, and the result, can differ from one rank's); `momentum` (optional) gets Σ f_i c_i of each new
  // node (ρ̄ u_s for an equilibrium refill).
  PetscErrorCode UncoverNodes(const std::vector<std::array<PetscInt, 3>> &nodes,
                              const std::vector<std::array<double, 3>> &u_s, std::vector<double> *rho_bar,
                              const std::vector<std::array<double, 3>> *refill_dir = nullptr,
                              std::vector<std::array<double, 3>> *momentum = nullptr);
  void Ownership(PetscInt start[3], PetscInt size[3]) const;

  // --- output ---
  // ρ, u and node type of the owned block into global vectors of DA1 (dof 1) and DA3 (dof 3).
  PetscErrorCode FillFields(Vec rho, Vec u, Vec type) const;
  // Checks stability first, so no NaN reaches a file.
  PetscErrorCode WriteFields(StructuredFieldWriter &writer, PetscInt step, double time);
  DM DA1() const { return da1_; }
  DM DA3() const { return da3_; }

  // --- checkpoint (lbm/lattice_state.cpp) ---
  // The whole state between steps: every owned node's post-collision populations f_i* (a dof-19
  // DMDA Vec over DA1's layout, whatever the AA parity), node types (DA1 Vec) and this rank's mass
  // change not yet taken stock of (PendingMassChange).
  PetscErrorCode GetState(Vec populations, Vec types) const;
  // Restores it into a lattice set up like the checkpointed one (same solids, covered nodes):
  // populations, the step count and its AA parity, the pending mass change. *mismatched: nodes
  // whose type differs from `types` (all ranks). Collective.
  PetscErrorCode SetState(Vec populations, Vec types, PetscInt steps, double pending_mass, PetscInt *mismatched);

  PetscInt StepsTaken() const { return step_; }
  const FluidParams &Params() const { return params_; }
  const PetscInt *Size() const { return n_; }
  MPI_Comm Comm() const { return comm_; }
  // Bytes of distribution, node-type and list storage on this rank.
  std::size_t MemoryBytes() const;

 private:
  struct StaticLink {
    std::int64_t src;         // local flat index of the owned fluid node (Post/Incoming find the rest)
    int dir, body;            // direction into the solid; body id (−1: a wall)
    std::array<double, 3> r;  // link midpoint (global lattice coordinates), the torque lever arm
    double q;                 // wall distance fraction (1/2: half-way)
    std::int64_t behind;      // fluid node x − c_b for q < 1/2 interpolation, −1: none
    double wall_term;         // 2 w_b ρ₀ (c_b·u_w)/c_s² of a moving wall (0: bodies, walls at rest)
  };
  struct MovingLink {
    std::int64_t src;
    int dir;
    std::int64_t behind;  // fluid node x − c_b for q < 1/2 interpolation, −1: none
  };
  std::int64_t Local(PetscInt i, PetscInt j, PetscInt k) const {
    return (i - start_[0] + 1) + sx_ * ((j - start_[1] + 1) + sy_ * (std::int64_t)(k - start_[2] + 1));
  }
  std::int64_t Offset(int q) const { return kC[q][0] + sx_ * (kC[q][1] + sy_ * (std::int64_t)kC[q][2]); }
  // 2 w_q ρ₀ (c_q·u)/c_s², the moving-wall term of link direction q, from c_q·u.
  double WallCorrection(int q, double c_dot_u) const { return wall_factor_[q] * c_dot_u; }
  std::array<double, kQ> wall_factor_{};  // 2 w_q ρ₀ / c_s² (Setup)
  PetscErrorCode BuildNeighbours();
  // (const: the observables rebuild stale runs before they sum over them)
  void BuildRuns() const;
  void AddStaticLinks(std::int64_t src);
  // The moving-wall term of the link from local node src along q into a wall node (0 at rest).
  double WallTerm(std::int64_t src, int q) const;
  WallFraction wall_fraction_;
  // push: send the halo to the nodes' owners (before an even sweep); else fill it from them.
  PetscErrorCode Exchange(bool push);
  // ρ of the fluid nodes on the owned block's faces into the halo of *rho (−1: not fluid).
  PetscErrorCode ExchangeDensity(std::vector<double> *rho) const;
  void DropCoveredLinks();
  PetscErrorCode CheckUncover(const std::array<PetscInt, 3> &ijk) const;
  void BounceBack();
  void BounceBackStatic();
  void BounceBackMoving();
  void BounceBackMovingInterpolated();
  // Puts back the boundaries' mass change evenly over the fluid (conserve_mass; collective).
  PetscErrorCode RestoreMass();
  // The direction k of the owned fluid neighbour x + c_k closest to `dir` (cos > 0) whose
  // non-equilibrium part the uncovered node x takes, or −1.
  int RefillNeighbour(const std::array<PetscInt, 3> &x, const std::array<double, 3> &dir) const;
  void MacroscopicAt(std::int64_t c, double *rho, double u[3]) const;
  PetscErrorCode SumFluid(double sum[8]) const;
  PetscErrorCode BodyForceTorque(int body, double ft[6]) const;
  double *Slot(int q) { return f_ + (std::size_t)q * stride_; }
  const double *Slot(int q) const { return f_ + (std::size_t)q * stride_; }
  // f_q*(c), the post-collision population of owned node c along c_q, where the AA layout holds it now.
  double &Post(int q, std::int64_t c) { return swapped_ ? Slot(Opposite(q))[c] : Slot(q)[c + Offset(q)]; }
  double Post(int q, std::int64_t c) const { return swapped_ ? Slot(Opposite(q))[c] : Slot(q)[c + Offset(q)]; }
  // Where the next sweep reads f_q(c), the population arriving at c along c_q.
  double &Incoming(int q, std::int64_t c) { return swapped_ ? Slot(Opposite(q))[c - Offset(q)] : Slot(q)[c]; }

  MPI_Comm comm_ = MPI_COMM_NULL;
  DM da1_ = nullptr, da3_ = nullptr;
  FluidParams params_;
  PetscInt n_[3] = {0, 0, 0}, start_[3] = {0, 0, 0}, size_[3] = {0, 0, 0};
  bool periodic_[3] = {true, true, true};
  PetscMPIInt nbr_[3][2] = {{-1, -1}, {-1, -1}, {-1, -1}};  // face neighbours (−1: wall)
  PetscMPIInt rank_ = 0;
  std::int64_t sx_ = 0, sy_ = 0, sz_ = 0;
  std::size_t stride_ = 0;          // doubles per population (padded)
  double *f_ = nullptr;             // populations, kQ slots of stride_ doubles (AA layout)
  bool swapped_ = false;            // after an even sweep (slot ī at x), else natural
  std::vector<std::uint8_t> type_;  // per local node, halo included
  std::vector<int> body_;           // static body id per local node (−1: none)
  mutable std::vector<FluidRun> runs_;
  std::vector<StaticLink> links_;
  std::vector<MovingLink> moving_;
  std::vector<double> moving_cu_;  // c_b·u_b per moving link (the wall term is wall_factor_[b] times it)
  std::vector<double> moving_momentum_;
  std::vector<double> moving_q_;     // crossing fraction per moving link (interpolated boundary)
  std::vector<double> moving_mass_;  // d_b per moving link, last step
  double mass_change_ = 0;           // MassChange()
  double mass_pending_ = 0;          // mass the boundaries added since the last Step() took stock
  int nbodies_ = 0;
  std::vector<double> body_ft_;  // per body: F (3) and Σ r × F about the origin (3)
  std::vector<double> sendbuf_, recvbuf_;
  PetscInt step_ = 0;
  bool hook_used_ = false, links_stale_ = false;  // stale: links of covered nodes remain
  mutable bool nodes_changed_ = false;            // runs_ predate a cover or uncover
};

}  // namespace lbfe::lbm
