#include "fem/fields.h"

namespace lbfe::fem {

PetscErrorCode SetupSolidWriter(const ElasticSolid &solid, const std::string &dir, const std::string &name,
                                TetMeshFieldWriter *writer) {
  PetscFunctionBeginUser;
  std::vector<PetscInt> cells(solid.CellVertices(0), solid.CellVertices(0) + 4 * solid.NumLocalCells());
  PetscCall(writer->Setup(solid.Comm(), dir, name, solid.Coordinates(), cells));
  PetscFunctionReturn(0);
}

PetscErrorCode WriteSolidState(const ElasticSolid &solid, TetMeshFieldWriter &writer, Vec u, PetscInt step,
                               double time) {
  std::vector<SymTensor> stress;
  PetscFunctionBeginUser;
  PetscCall(solid.CellStrainStress(u, nullptr, &stress));
  CellField vm{std::vector<double>(stress.size()), "von_mises"};
  for (size_t c = 0; c < stress.size(); ++c) vm.values[c] = VonMises(stress[c]);
  PetscCall(VecSetBlockSize(u, 3));
  PetscCall(writer.Write(step, time, {{u, "displacement"}}, {vm}));
  PetscFunctionReturn(0);
}

PetscErrorCode WriteSolidFields(const ElasticSolid &solid, Vec u, const std::string &dir, const std::string &name,
                                PetscInt step, double time) {
  TetMeshFieldWriter writer;
  PetscFunctionBeginUser;
  PetscCall(SetupSolidWriter(solid, dir, name, &writer));
  PetscCall(WriteSolidState(solid, writer, u, step, time));
  PetscFunctionReturn(0);
}

}  // namespace lbfe::fem
