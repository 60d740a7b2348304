// Wall-clock timers per module, tied to PETSc log stages so that `-log_view` shows the same split.
#pragma once

#include <petscsys.h>

#include <array>
#include <nlohmann/json.hpp>

namespace lbfe {

enum class Module { Setup, LBM, FE, Coupling, Contact, IO, Count };

const char *ModuleName(Module m);

class Timers {
 public:
  // Registers one PETSc log stage per module (idempotent).
  PetscErrorCode Register();
  PetscErrorCode Push(Module m);
  PetscErrorCode Pop(Module m);
  double Seconds(Module m) const { return seconds_[static_cast<int>(m)]; }
  // Module name -> seconds, maximum over ranks (collective).
  PetscErrorCode ToJson(MPI_Comm comm, nlohmann::json *out) const;

 private:
  static constexpr int kCount = static_cast<int>(Module::Count);
  std::array<PetscLogStage, kCount> stages_{};
  std::array<double, kCount> seconds_{};
  std::array<double, kCount> started_{};
  std::array<int, kCount> depth_{};
  bool registered_ = false;
};

// Times a scope under one module: RAII push/pop of the module's log stage.
class ScopedTimer {
 public:
  ScopedTimer(Timers &t, Module m) : t_(t), m_(m) { ok_ = t_.Push(m_) == 0; }
  ~ScopedTimer() {
    if (ok_) (void)t_.Pop(m_);
  }
  ScopedTimer(const ScopedTimer &) = delete;
  ScopedTimer &operator=(const ScopedTimer &) = delete;

 private:
  Timers &t_;
  Module m_;
  bool ok_;
};

}  // namespace lbfe
