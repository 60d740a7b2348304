#include "coupling/fe_surface.h"

#include "coupling/element_size.h"

namespace lbfe::coupling {

PetscErrorCode SourceFromSolid(const fem::SolidSurface &surface, const MeshPlacement &place, SourceSurface *out) {
  PetscFunctionBeginUser;
  const auto &ids = surface.Vertices();
  const auto &X = surface.ReferencePositions();
  const auto &u = surface.Displacements();
  const auto &v = surface.Velocities();
  PetscCheck(X.size() == 3 * ids.size() && u.size() == X.size() && v.size() == X.size(), PETSC_COMM_SELF,
             PETSC_ERR_ORDER,
             "SolidSurface has %zu vertices but %zu/%zu/%zu position values: call Build and Update first", ids.size(),
             X.size(), u.size(), v.size());
  out->tri.clear();
  out->body.clear();
  for (const auto &t : surface.Triangles()) {
    if (place.wetted && !place.wetted(t.face_tag)) continue;
    out->tri.push_back(t.v);
    out->body.push_back(t.body);
  }
  // The vertices the wetted triangles use (all of them when every triangle is wetted).
  std::vector<size_t> keep;
  if (place.wetted) {
    std::vector<char> used(ids.size(), 0);
    for (const auto &t : out->tri)
      for (PetscInt g : t) used[surface.LocalIndex(g)] = 1;
    for (size_t j = 0; j < ids.size(); ++j)
      if (used[j]) keep.push_back(j);
  } else {
    keep.resize(ids.size());
    for (size_t j = 0; j < ids.size(); ++j) keep[j] = j;
  }
  out->vertex.resize(keep.size());
  out->x.resize(keep.size());
  out->v.resize(keep.size());
  const double to_lu_velocity = place.units.ToLatticeVelocity(1.0);
  for (size_t i = 0; i < keep.size(); ++i) {
    const size_t j = keep[i];
    out->vertex[i] = ids[j];
    for (int a = 0; a < 3; ++a) {
      out->x[i][a] = place.units.ToLatticeLength(X[3 * j + a] + u[3 * j + a]) + place.offset[a];
      out->v[i][a] = v[3 * j + a] * to_lu_velocity;
    }
  }
  PetscFunctionReturn(0);
}

PetscErrorCode CoupledSolid::Setup(lbm::LatticeFluid &fluid, const std::array<bool, 3> &periodic,
                                   fem::SolidSurface &surface, fem::TimeIntegrator &solid, const MeshPlacement &place,
                                   const CouplingParameters &p, Timers &timers) {
  PetscFunctionBeginUser;
  fluid_ = &fluid;
  surface_ = &surface;
  solid_ = &solid;
  timers_ = &timers;
  place_ = place;
  ScopedTimer t(timers, Module::Coupling);
  SourceSurface mine;
  PetscCall(SourceFromSolid(surface, place, &mine));
  // l_fea on the surface as it is meshed (docs/references.md, Coupling).
  TriangleSurface own;
  own.x = mine.x;
  own.v = mine.v;
  for (const auto &tri : mine.tri) own.tri.push_back({mine.Find(tri[0]), mine.Find(tri[1]), mine.Find(tri[2])});
  own.body = mine.body;
  EdgeStats stats;
  bool warned;
  PetscCall(SurfaceEdgeStats(fluid.Comm(), own, &stats));
  PetscCall(CheckElementSize(fluid.Comm(), stats, p.l_fea, p.l_fea_tolerance, &warned));
  mean_edge_ = stats.mean;
  PetscCall(coupling_.Setup(fluid, periodic, p));
  PetscCall(coupling_.Start(mine));
  PetscFunctionReturn(0);
}

PetscErrorCode CoupledSolid::Step() {
  PetscFunctionBeginUser;
  // 1. Fluid with bounce-back at u_b(t_n); link forces collected every LB step.
  for (PetscInt k = 0; k < coupling_.Parameters().lb_steps_per_fe; ++k) {
    {
      ScopedTimer t(*timers_, Module::LBM);
      PetscCall(fluid_->Step());
    }
    ScopedTimer t(*timers_, Module::Coupling);
    PetscCall(coupling_.CollectLinkForces());
  }
  // 2. Averaged forces to the ranks holding the vertices, in newtons, for the next solid step.
  {
    ScopedTimer t(*timers_, Module::Coupling);
    const double t0 = MPI_Wtime();
    PetscCall(coupling_.TotalForce(&last_force_));
    std::vector<PetscInt> ids;
    std::vector<Vec3> f;
    const double t1 = MPI_Wtime();  // ReturnForces times itself
    // The drag's reduction is the first collective after the fluid step: the time there is the
    // wait for the slowest rank's LB step.
    coupling_.AddStageSeconds(CouplingStage::Wait, t1 - t0);
    PetscCall(coupling_.ReturnForces(&ids, &f));
    const double t2 = MPI_Wtime();
    std::vector<double> newton(3 * f.size());
    for (size_t j = 0; j < f.size(); ++j)
      for (int a = 0; a < 3; ++a) newton[3 * j + a] = place_.units.Force(f[j][a]);
    PetscCall(surface_->AddNodalForces(ids, newton));
    if (accumulate_)
      PetscCall(VecSetValuesBlocked(accumulate_, (PetscInt)ids.size(), ids.data(), newton.data(), ADD_VALUES));
    coupling_.AddStageSeconds(CouplingStage::ReturnForces, MPI_Wtime() - t2);
  }
  if (before_solid_) PetscCall(before_solid_());
  // 3. Newmark step; the surface's new X + u and v.
  {
    ScopedTimer t(*timers_, Module::FE);
    PetscCall(solid_->Step());
    PetscCall(surface_->Update(*solid_));
  }
  // 4. Move the surface on the lattice: re-flag, cover/uncover, links at u_b(t_{n+1}).
  ScopedTimer t(*timers_, Module::Coupling);
  const double t0 = MPI_Wtime();
  PetscCall(SourceFromSolid(*surface_, place_, &mine_));
  coupling_.AddStageSeconds(CouplingStage::Source, MPI_Wtime() - t0);
  PetscCall(coupling_.Move(mine_));
  PetscFunctionReturn(0);
}

}  // namespace lbfe::coupling
