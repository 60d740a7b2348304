#include "lbm/lattice_state.h"

namespace lbfe::lbm {

PetscErrorCode LatticeFluid::GetState(Vec populations, Vec types) const {
  PetscScalar ****f, ***t;
  DM da;
  PetscFunctionBeginUser;
  PetscCall(VecGetDM(populations, &da));
  PetscCall(DMDAVecGetArrayDOF(da, populations, &f));
  PetscCall(DMDAVecGetArray(da1_, types, &t));
  for (PetscInt k = start_[2]; k < start_[2] + size_[2]; ++k)
    for (PetscInt j = start_[1]; j < start_[1] + size_[1]; ++j)
      for (PetscInt i = start_[0]; i < start_[0] + size_[0]; ++i) {
        const std::int64_t c = Local(i, j, k);
        for (int q = 0; q < kQ; ++q) f[k][j][i][q] = Post(q, c);
        t[k][j][i] = type_[c];
      }
  PetscCall(DMDAVecRestoreArrayDOF(da, populations, &f));
  PetscCall(DMDAVecRestoreArray(da1_, types, &t));
  PetscFunctionReturn(0);
}

// Post() writes f_i*(x) where the next step reads it: after an odd step that is slot i at x + c_i,
// in the halo for the nodes on the block's faces, which the next step's push exchange hands to the
// neighbour as it would have after the uninterrupted step. No other halo value is read.
PetscErrorCode LatticeFluid::SetState(Vec populations, Vec types, PetscInt steps, double pending_mass,
                                      PetscInt *mismatched) {
  const PetscScalar ****f, ***t;
  DM da;
  PetscFunctionBeginUser;
  swapped_ = steps % 2 == 1;  // each step flips the layout; Initialise leaves it natural
  step_ = steps;
  mass_pending_ = pending_mass;
  PetscInt bad = 0;
  PetscCall(VecGetDM(populations, &da));
  PetscCall(DMDAVecGetArrayDOFRead(da, populations, &f));
  PetscCall(DMDAVecGetArrayRead(da1_, types, &t));
  for (PetscInt k = start_[2]; k < start_[2] + size_[2]; ++k)
    for (PetscInt j = start_[1]; j < start_[1] + size_[1]; ++j)
      for (PetscInt i = start_[0]; i < start_[0] + size_[0]; ++i) {
        const std::int64_t c = Local(i, j, k);
        for (int q = 0; q < kQ; ++q) Post(q, c) = PetscRealPart(f[k][j][i][q]);
        if ((double)type_[c] != PetscRealPart(t[k][j][i])) ++bad;
      }
  PetscCall(DMDAVecRestoreArrayDOFRead(da, populations, &f));
  PetscCall(DMDAVecRestoreArrayRead(da1_, types, &t));
  PetscCallMPI(MPI_Allreduce(&bad, mismatched, 1, MPIU_INT, MPI_SUM, comm_));
  PetscFunctionReturn(0);
}

LatticeCheckpoint::LatticeCheckpoint(LatticeFluid &fluid, std::string part) : fluid_(fluid), part_(std::move(part)) {}

LatticeCheckpoint::~LatticeCheckpoint() {
  if (da19_) (void)DMDestroy(&da19_);
}

PetscErrorCode LatticeCheckpoint::Vectors(Vec *f, Vec *types) const {
  PetscFunctionBeginUser;
  if (!da19_) PetscCall(DMDACreateCompatibleDMDA(fluid_.DA1(), kQ, &da19_));
  PetscCall(DMCreateGlobalVector(da19_, f));
  PetscCall(DMCreateGlobalVector(fluid_.DA1(), types));
  PetscFunctionReturn(0);
}

// One entry per rank.
static PetscErrorCode RankVector(MPI_Comm comm, Vec *v) {
  PetscFunctionBeginUser;
  PetscCall(VecCreateMPI(comm, 1, PETSC_DETERMINE, v));
  PetscFunctionReturn(0);
}

PetscErrorCode LatticeCheckpoint::Save(CheckpointWriter &w) const {
  Vec f, types, pending;
  PetscMPIInt rank;
  PetscFunctionBeginUser;
  PetscCall(Vectors(&f, &types));
  PetscCall(fluid_.GetState(f, types));
  PetscCall(w.Vector(part_, "populations", f));
  PetscCall(w.Vector(part_, "node_type", types));
  PetscCall(w.Int(part_, "steps", fluid_.StepsTaken()));
  PetscCallMPI(MPI_Comm_rank(fluid_.Comm(), &rank));
  PetscCall(RankVector(fluid_.Comm(), &pending));
  PetscCall(VecSetValue(pending, rank, fluid_.PendingMassChange(), INSERT_VALUES));
  PetscCall(VecAssemblyBegin(pending));
  PetscCall(VecAssemblyEnd(pending));
  PetscCall(w.Vector(part_, "pending_mass", pending));
  PetscCall(VecDestroy(&pending));
  PetscCall(VecDestroy(&f));
  PetscCall(VecDestroy(&types));
  PetscFunctionReturn(0);
}

// Each rank's pending mass change on the same rank count; on another, their sum on rank 0 (the
// total is what mass conservation puts back).
static PetscErrorCode LoadPendingMass(CheckpointReader &r, const std::string &part, MPI_Comm comm, double *mine) {
  PetscMPIInt rank, size;
  std::vector<double> all;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCall(r.Array(part, "pending_mass", &all));
  *mine = 0;
  if ((PetscMPIInt)all.size() == size)
    *mine = all[rank];
  else if (rank == 0)
    for (double m : all) *mine += m;
  PetscFunctionReturn(0);
}

PetscErrorCode LatticeCheckpoint::Load(CheckpointReader &r) {
  Vec f, types;
  std::int64_t steps;
  PetscInt mismatched;
  PetscFunctionBeginUser;
  PetscCall(Vectors(&f, &types));
  PetscCall(r.Vector(part_, "populations", f));
  PetscCall(r.Vector(part_, "node_type", types));
  PetscCall(r.Int(part_, "steps", &steps));
  double pending = 0;
  PetscCall(LoadPendingMass(r, part_, fluid_.Comm(), &pending));
  PetscCall(fluid_.SetState(f, types, (PetscInt)steps, pending, &mismatched));
  PetscCall(VecDestroy(&f));
  PetscCall(VecDestroy(&types));
  PetscCheck(mismatched == 0, fluid_.Comm(), PETSC_ERR_ARG_INCOMP,
             "Checkpoint '%s': %" PetscInt_FMT
             " lattice nodes have another type (fluid, solid, covered) than in the checkpointed run: the geometry "
             "differs (other options or revision); give that run's options or start without -restart",
             r.Path().c_str(), mismatched);
  PetscFunctionReturn(0);
}

}  // namespace lbfe::lbm
