#include "core/units.h"

namespace lbfe {

LatticeUnits LatticeUnits::FromViscosity(double dx, double nu, double tau, double rho) {
  LatticeUnits u;
  u.dx = dx;
  u.rho = rho;
  u.dt = LatticeViscosity(tau) * dx * dx / nu;
  return u;
}

nlohmann::json LatticeUnits::ToJson() const {
  return {{"dx_m", dx},
          {"dt_s", dt},
          {"rho_kg_m3", rho},
          {"velocity_m_s", Velocity(1.0)},
          {"viscosity_m2_s", Viscosity(1.0)},
          {"force_N", Force(1.0)},
          {"stress_Pa", Stress(1.0)}};
}

PetscErrorCode LatticeUnits::Print(MPI_Comm comm) const {
  PetscFunctionBeginUser;
  PetscCall(PetscPrintf(comm,
                        "Units: 1 lu = %.6g m, 1 step = %.6g s, 1 density unit = %.6g kg/m^3\n"
                        "       velocity 1 lu/step = %.6g m/s, viscosity 1 lu^2/step = %.6g m^2/s,\n"
                        "       force 1 lu = %.6g N, stress 1 lu = %.6g Pa\n",
                        dx, dt, rho, Velocity(1.0), Viscosity(1.0), Force(1.0), Stress(1.0)));
  PetscFunctionReturn(0);
}

}  // namespace lbfe
