// Static equilibrium of an elastic solid in contact (a dry run): K u = F + F_c(u), with the
// Dirichlet values held at what u has on entry.
//
// The contact force is nonlinear and switches on and off, so the solve iterates
//   (K + D) u_{k+1} = F + F_c(u_k) + D u_k,
// D the lumped contact tangent (SolidContact::AddTangent) scaled by `tangent_scale`, refreshed (and
// K + D factored again) while the contact set settles. With D at least the true contact tangent,
// the error contracts every iteration (the iteration matrix (K + D)^-1 (D - K_c) has eigenvalues in
// [0, 1)); the lumped tangent bounds the consistent one of a plane contact, twice it that of a body
// pair, hence the default scale 2. A fixed point is an exact equilibrium of the discrete problem.
#pragma once

#include <vector>

#include "contact/solid_contact.h"
#include "core/options.h"
#include "fem/elasticity.h"

namespace lbfe::contact {

struct StaticsParameters {
  PetscReal rtol = 1e-7;  // converged when max |u_{k+1} - u_k| <= rtol max |u|
  PetscInt max_iterations = 400;
  PetscInt refresh_interval = 5;    // iterations between tangent refreshes after the first few
  PetscInt newton_iterations = 10;  // the first iterations refresh the tangent every time
  PetscReal tangent_scale = 2.0;
  PetscReal regularisation = 1e-3;  // D also holds this multiple of K's diagonal
  PetscInt anderson_depth = 6;      // Anderson mixing over this many steps (0: plain iteration)
  bool monitor = false;             // print each iteration
};

// -contact_statics_rtol, -contact_statics_max_it, -contact_statics_monitor in an open OptionsBlock.
PetscErrorCode ReadStaticsOptions(OptionsBlock &opts, StaticsParameters *p);

struct StaticsReport {
  PetscInt iterations = 0, factorizations = 0;
  PetscReal change = 0;    // last relative update
  PetscReal residual = 0;  // |K u - F - F_c(u)| on the free dofs over |F_c| (or |F|)
  bool converged = false;
};

class ContactStatics {
 public:
  ~ContactStatics();
  PetscErrorCode Setup(fem::ElasticSolid &solid, fem::SolidSurface &surface, SolidContact &contact,
                       const StaticsParameters &p);
  // Collective. u: initial guess, with the prescribed values at constrained dofs; the equilibrium
  // on return (the surface and the contact totals are those of the returned u).
  PetscErrorCode Solve(Vec F, Vec u, StaticsReport *report);

 private:
  PetscErrorCode Factor(Vec u);
  PetscErrorCode Map(Vec F, Vec u, Vec G);
  PetscErrorCode Mix(Vec G, Vec f, Vec u);
  void ClearHistory();
  PetscErrorCode Residual(Vec F, Vec u, Vec fc, PetscReal *r);

  fem::ElasticSolid *solid_ = nullptr;
  fem::SolidSurface *surface_ = nullptr;
  SolidContact *contact_ = nullptr;
  StaticsParameters p_;
  Mat A_ = nullptr, Ac_ = nullptr;  // K + D, and the same constrained
  KSP ksp_ = nullptr;
  Vec fc_ = nullptr, rhs_ = nullptr, lift_ = nullptr, work_ = nullptr;
  Vec G_ = nullptr, f_ = nullptr, Gprev_ = nullptr, fprev_ = nullptr;
  std::vector<Vec> dG_, df_;
  bool have_previous_ = false;
};

}  // namespace lbfe::contact
