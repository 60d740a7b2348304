// A scene's time-loop state in the checkpoint's "scene" part, written and read through one list of
// its named fields: the scene lists them once, in
//   template <class Fields> PetscErrorCode LoopFields(Fields &f) { f.Int("steps", &loop_.steps); ... }
// and LoopCheckpoint([this](auto &f) { return LoopFields(f); }) saves them with a LoopFieldWriter
// and restores them with a LoopFieldReader, so a field cannot be saved under one name and read
// under another, or saved and never read.
#pragma once

#include <petscsys.h>

#include <cstdint>
#include <vector>

#include "io/checkpoint_control.h"

namespace lbfe {

class LoopFieldWriter {
 public:
  explicit LoopFieldWriter(CheckpointWriter &w) : w_(w) {}
  PetscErrorCode Int(const char *name, PetscInt *v) { return w_.Int(kPart, name, *v); }
  PetscErrorCode Real(const char *name, double *v) { return w_.Real(kPart, name, *v); }
  PetscErrorCode Bool(const char *name, bool *v) { return w_.Int(kPart, name, *v ? 1 : 0); }
  PetscErrorCode Array(const char *name, std::vector<double> *v) { return w_.Array(kPart, name, *v); }

 private:
  static constexpr const char *kPart = "scene";
  CheckpointWriter &w_;
};

class LoopFieldReader {
 public:
  explicit LoopFieldReader(CheckpointReader &r) : r_(r) {}
  PetscErrorCode Int(const char *name, PetscInt *v) {
    std::int64_t i;
    PetscFunctionBeginUser;
    PetscCall(r_.Int(kPart, name, &i));
    *v = (PetscInt)i;
    PetscFunctionReturn(0);
  }
  PetscErrorCode Real(const char *name, double *v) { return r_.Real(kPart, name, v); }
  PetscErrorCode Bool(const char *name, bool *v) {
    std::int64_t i;
    PetscFunctionBeginUser;
    PetscCall(r_.Int(kPart, name, &i));
    *v = i != 0;
    PetscFunctionReturn(0);
  }
  PetscErrorCode Array(const char *name, std::vector<double> *v) { return r_.Array(kPart, name, v); }

 private:
  static constexpr const char *kPart = "scene";
  CheckpointReader &r_;
};

// The checkpointed state whose fields `fields(f)` lists (f a LoopFieldWriter or LoopFieldReader).
template <class Fields>
CheckpointState LoopCheckpoint(Fields fields) {
  return CheckpointState(
      [fields](CheckpointWriter &w) mutable {
        LoopFieldWriter f(w);
        return fields(f);
      },
      [fields](CheckpointReader &r) mutable {
        LoopFieldReader f(r);
        return fields(f);
      });
}

}  // namespace lbfe
