// The lattice side of the LB–FE coupling (docs/references.md: Lattice Boltzmann, Coupling): a moving triangulated
// surface, held by whichever ranks hold it (SourceSurface, lattice units), drives the fluid's moving-wall links; the
// link forces and the momentum of covered and uncovered nodes go back to those ranks as vertex forces. One coupled step
// (staggered, MacMeccan et al. 2009):
//   1. fluid steps with bounce-back at u_b(t_n)       (LatticeFluid::Step, then CollectLinkForces)
//   2. vertex forces to their source ranks             (ReturnForces; the caller hands them to the solid)
//   3. the solid steps; its new surface comes back     (the caller)
//   4. Move: motion check, route, re-flag near the surface, cover/uncover in the fluid, new links
//      with u_b(t_{n+1}).
// The FE-specific part (SI units, fem::SolidSurface) is in coupling/fe_surface.h.
#pragma once

#include <petscsys.h>

#include "core/options.h"
#include "coupling/impulse_release.h"
#include "coupling/surface_exchange.h"
#include "coupling/surface_lattice.h"
#include "coupling/transfer.h"
#include "lbm/lattice.h"

namespace lbfe::coupling {

// Link forces on the moving surface: the plain momentum exchange F_b = s_b c_b, or its
// Galilean-invariant form F_b = s_b c_b − d_b u_b in the frame of the wall (Wen et al. 2014; d_b the
// mass the link took from the fluid, lbm/moving_boundary.h).
enum class MomentumExchange { Standard, Galilean };
// Uncovered nodes: f^eq(ρ̄, u_s), or that plus the non-equilibrium part of the fluid neighbour along
// the surface normal (Caiazzo 2008).
enum class Refill { Equilibrium, Extrapolated };

struct CouplingParameters {
  double l_fea = 2.0;            // intended FE element size / lattice spacing
  double l_fea_tolerance = 0.5;  // warn when the mean surface edge is off l_fea by more (relative)
  PetscInt lb_steps_per_fe = 1;  // LB steps per FE step (forces averaged over them)
  double max_motion = 0.5;       // largest surface motion per FE step (lattice spacings)
  PetscInt halo = 4;             // nodes beyond each rank's block kept in the node states
  // A cut link's crossing is computed again once its triangle's vertices have moved more than this
  // (lattice spacings) since; 0: every link every step (SurfaceLattice::SetLinkTolerance).
  double link_tolerance = SurfaceLattice::kDefaultLinkTolerance;
  MomentumExchange exchange = MomentumExchange::Standard;
  Refill refill = Refill::Equilibrium;
  ImpulseReleaseParameters release;  // covered/uncovered nodes' momentum: at once, or over a crossing
};

// -coupling_l_fea, -coupling_lb_steps_per_fe, -coupling_max_motion, -coupling_halo,
// -coupling_link_tolerance, -coupling_momentum_exchange, -coupling_refill, -coupling_impulse_release.
PetscErrorCode ReadCouplingOptions(OptionsBlock &opts, CouplingParameters *p);

struct CouplingCounters {
  PetscInt links = 0, covered = 0, uncovered = 0;  // this rank, last Move (links: current)
  PetscInt received_triangles = 0;
  double max_motion = 0;  // lattice spacings, last Move (all ranks)
};

// Parts of the coupling's cost (everything that is neither the LB step nor the FE step), timed apart:
// the surface from the solid (the caller's), the motion check, routing, placing and laying out the
// triangles, node states and flipped nodes, the link set and crossings, covering, uncovering, the
// links handed to the fluid, link forces after each LB step, forces back to the solid; and Wait, the
// time in the few-byte collectives that open the exchanges (counts, the uncover count): there a rank
// waits for the slowest one to finish its fluid or solid step, so on several ranks it measures the
// imbalance of those steps (and the collective's latency), not coupling work.
enum class CouplingStage {
  Source,
  Motion,
  Route,
  Place,
  Classify,
  Links,
  Cover,
  Uncover,
  SetLinks,
  LinkForces,
  ReturnForces,
  Wait,
  Count
};
constexpr int kCouplingStages = static_cast<int>(CouplingStage::Count);
const char *CouplingStageName(CouplingStage s);
using CouplingSeconds = std::array<double, kCouplingStages>;

class LatticeCoupling {
 public:
  // `periodic`: the fluid's periodic axes (as given to LatticeFluid::Setup).
  PetscErrorCode Setup(lbm::LatticeFluid &fluid, const std::array<bool, 3> &periodic, const CouplingParameters &p);
  // Collective. Routes every body reaching each rank, flags its nodes, covers the solid ones in the
  // fluid (their populations are discarded: the start state), sets the links at u_b(t_0).
  PetscErrorCode Start(const SourceSurface &mine);
  // After each LatticeFluid::Step: adds the link forces of that step to the vertex forces.
  PetscErrorCode CollectLinkForces();
  // Collective. The vertex forces gathered since the last call, averaged per LB step (lattice units),
  // summed onto the ranks that sent the vertices; also resets them.
  PetscErrorCode ReturnForces(std::vector<PetscInt> *ids, std::vector<Vec3> *forces);
  // Collective. The surface's new position and velocity.
  PetscErrorCode Move(const SourceSurface &mine);

  // Sum over ranks of the force the fluid put on the surface in the LB steps since the last
  // ReturnForces, per LB step (links + covered/uncovered), lattice units; collective.
  PetscErrorCode TotalForce(Vec3 *force) const;
  const CouplingCounters &Counters() const { return counters_; }
  const SurfaceLattice &Lattice() const { return lattice_; }
  const TriangleSurface &LocalSurface() const { return local_; }
  const CouplingParameters &Parameters() const { return params_; }
  // The covered/uncovered nodes' momentum held back for release (-coupling_impulse_release crossing).
  const ImpulseRelease &Release() const { return release_; }
  // Seconds per stage since Setup, each the maximum over ranks; collective.
  PetscErrorCode StageSeconds(CouplingSeconds *out) const;
  // What a restart on the same ranks needs to continue bit for bit (coupling/coupling_state.h): the
  // routed surface's identity, the impulses of the nodes the last Move covered and uncovered (not yet
  // handed to the solid) and the surface lattice's kept crossings (SurfaceLattice::SaveKept),
  // flattened.
  void SaveState(std::vector<double> *out) const;
  // After Start, at the surface that was saved (`mine`): routes it as a Move does and puts the state
  // back; *restored false when the routing differs (the crossings are then exact at `mine`, and the
  // pending impulses are lost). Collective.
  PetscErrorCode RestoreState(const SourceSurface &mine, const std::vector<double> &in, bool *restored);
  // Time a caller spent on a coupling stage (CouplingStage::Source, ReturnForces' unit conversion).
  void AddStageSeconds(CouplingStage s, double seconds) { seconds_[static_cast<int>(s)] += seconds; }

 private:
  // Seconds a stage's timer counted that were spent waiting in an exchange: moved to Wait.
  void MoveToWait(CouplingStage s, double seconds) {
    seconds_[static_cast<int>(s)] -= seconds;
    seconds_[static_cast<int>(CouplingStage::Wait)] += seconds;
  }
  // Hands the links to the fluid: the whole list when it changed since the fluid's last
  // SetMovingLinks (or `relist`), else only their velocities.
  PetscErrorCode SetLinks(bool relist);
  // The steps of Move: the motion check (true: any rank holds vertices it did not hold before), the
  // route, covering, uncovering.
  PetscErrorCode CheckMotion(const SourceSurface &mine, bool *any_new);
  PetscErrorCode RouteSurface(const SourceSurface &mine);
  PetscErrorCode CoverFlipped();
  PetscErrorCode UncoverFlipped();
  // After a Route that changed the local surface: the release's shares of the vertices that left
  // it, paid whole into leaving_ (to the ranks the vertices came from) and total_.
  PetscErrorCode PayLeavingShares();
  // SaveState's and RestoreState's part for leaving_.
  void SaveLeaving(std::vector<double> *out) const;
  bool RestoreLeaving(const std::vector<double> &in, size_t *pos);

  lbm::LatticeFluid *fluid_ = nullptr;
  CouplingParameters params_;
  SurfaceLattice lattice_;
  SurfaceExchange exchange_;
  TriangleSurface local_;
  std::vector<Vec3> vertex_force_;  // accumulated impulse per local vertex
  LinkTransfer transfer_;           // the links' compact copies for the per-step transfer
  // Per-step buffers, kept so that a step allocates nothing: the links whose q changed and their q,
  // the links as the fluid takes them.
  std::vector<int32_t> changed_copies_;
  std::vector<double> link_q_;
  std::vector<lbm::CutLink> fluid_links_;
  // Link list changes since the fluid took the whole list: SurfaceLattice::LinkListChanged of every
  // lattice update since.
  bool links_stale_ = true;
  Vec3 total_{0, 0, 0};  // accumulated impulse on this rank
  PetscInt collected_steps_ = 0;
  std::vector<PetscInt> previous_ids_;  // source-side positions at the last Move (motion check)
  std::vector<Vec3> previous_x_;
  CouplingCounters counters_;
  CouplingSeconds seconds_{};         // this rank; Place, Classify and Links are the lattice's own
  ImpulseRelease release_;            // the covered/uncovered nodes' momentum, when released over a crossing
  std::vector<RemoteForce> leaving_;  // shares paid on leaving, for the next ReturnForces
};

}  // namespace lbfe::coupling
