#include "core/options.h"

#include <algorithm>
#include <sstream>

namespace lbfe {

OptionsBlock::OptionsBlock(MPI_Comm comm, const char *title, nlohmann::json *record, const char *prefix)
    : comm_(comm), title_(title), prefix_(prefix ? prefix : ""), record_(record) {}

PetscErrorCode OptionsBlock::Begin() {
  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(&items_, sizeof(items_)));
  items_.count = 1;
  PetscCall(PetscOptionsBegin_Private(&items_, comm_, prefix_.empty() ? nullptr : prefix_.c_str(),
                                      title_.c_str(), nullptr));
  open_ = true;
  PetscFunctionReturn(0);
}

PetscErrorCode OptionsBlock::End() {
  PetscFunctionBeginUser;
  if (open_) PetscCall(PetscOptionsEnd_Private(&items_));
  open_ = false;
  PetscFunctionReturn(0);
}

void OptionsBlock::Record(const char *name, const nlohmann::json &value) {
  if (!record_) return;
  std::string key = prefix_ + std::string(name + (name[0] == '-' ? 1 : 0));
  (*record_)[key] = value;
}

bool OptionsBlock::WasSet(const char *name) const {
  return std::find(set_.begin(), set_.end(), std::string(name)) != set_.end();
}

PetscErrorCode OptionsBlock::Int(const char *name, const char *help, PetscInt *value, PetscInt lo, PetscInt hi) {
  PetscBool set = PETSC_FALSE;
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsInt_Private(&items_, name, help, "", *value, value, &set, PETSC_MIN_INT, PETSC_MAX_INT));
  PetscCheck(*value >= lo && *value <= hi, comm_, PETSC_ERR_ARG_OUTOFRANGE,
             "Option %s%s = %" PetscInt_FMT " is out of range: allowed %" PetscInt_FMT " .. %" PetscInt_FMT,
             prefix_.c_str(), name, *value, lo, hi);
  if (set) set_.push_back(name);
  Record(name, static_cast<long long>(*value));
  PetscFunctionReturn(0);
}

PetscErrorCode OptionsBlock::Real(const char *name, const char *help, PetscReal *value, PetscReal lo, PetscReal hi,
                                  bool open_lo, bool open_hi) {
  PetscBool set = PETSC_FALSE;
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsReal_Private(&items_, name, help, "", *value, value, &set));
  PetscCheck(!PetscIsInfOrNanReal(*value), comm_, PETSC_ERR_ARG_OUTOFRANGE, "Option %s%s is not a finite number",
             prefix_.c_str(), name);
  const bool ok_lo = open_lo ? *value > lo : *value >= lo;
  const bool ok_hi = open_hi ? *value < hi : *value <= hi;
  PetscCheck(ok_lo && ok_hi, comm_, PETSC_ERR_ARG_OUTOFRANGE, "Option %s%s = %g is out of range: allowed %s%g, %g%s",
             prefix_.c_str(), name, (double)*value, open_lo ? "(" : "[", (double)lo, (double)hi, open_hi ? ")" : "]");
  if (set) set_.push_back(name);
  Record(name, static_cast<double>(*value));
  PetscFunctionReturn(0);
}

PetscErrorCode OptionsBlock::Bool(const char *name, const char *help, PetscBool *value) {
  PetscBool set = PETSC_FALSE;
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsBool_Private(&items_, name, help, "", *value, value, &set));
  if (set) set_.push_back(name);
  Record(name, static_cast<bool>(*value));
  PetscFunctionReturn(0);
}

PetscErrorCode OptionsBlock::String(const char *name, const char *help, std::string *value) {
  char buf[PETSC_MAX_PATH_LEN];
  PetscBool set = PETSC_FALSE;
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsString_Private(&items_, name, help, "", value->c_str(), buf, sizeof(buf), &set));
  if (set) {
    *value = buf;
    set_.push_back(name);
  }
  Record(name, *value);
  PetscFunctionReturn(0);
}

PetscErrorCode OptionsBlock::Choice(const char *name, const char *help, const std::vector<std::string> &choices,
                                    PetscInt *index) {
  std::vector<const char *> list;
  PetscBool set = PETSC_FALSE;
  char given[256] = "";
  PetscBool has = PETSC_FALSE;
  PetscFunctionBeginUser;
  for (const auto &c : choices) list.push_back(c.c_str());
  // PETSc's EList error does not list the valid choices: check first, with a message that does.
  PetscCall(PetscOptionsGetString(nullptr, prefix_.empty() ? nullptr : prefix_.c_str(), name, given, sizeof(given),
                                  &has));
  if (has) {
    std::string all;
    bool found = false;
    for (const auto &c : choices) {
      all += (all.empty() ? "" : "|") + c;
      found = found || c == given;
    }
    PetscCheck(found, comm_, PETSC_ERR_ARG_OUTOFRANGE, "Option %s%s: unknown value '%s'; allowed: %s",
               prefix_.c_str(), name, given, all.c_str());
  }
  PetscCall(PetscOptionsEList_Private(&items_, name, help, "", list.data(), (PetscInt)list.size(),
                                      list[*index], index, &set));
  if (set) set_.push_back(name);
  Record(name, choices[*index]);
  PetscFunctionReturn(0);
}

PetscErrorCode OptionsBlock::RealArray(const char *name, const char *help, std::vector<PetscReal> *values) {
  PetscInt n = 64;
  std::vector<PetscReal> buf(64);
  PetscBool set = PETSC_FALSE;
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsRealArray_Private(&items_, name, help, "", buf.data(), &n, &set));
  if (set) {
    values->assign(buf.begin(), buf.begin() + n);
    set_.push_back(name);
  }
  Record(name, *values);
  PetscFunctionReturn(0);
}

// Options PETSc reads lazily, after a solve or at destruction: -*_view*, -*_converged_reason.
static bool IsLazyViewerOption(const std::string &name) {
  return name.find("_view") != std::string::npos || name.rfind("view", 0) == 0 ||
         name.find("converged_reason") != std::string::npos;
}

PetscErrorCode CheckAllOptionsUsed(MPI_Comm comm, bool final) {
  PetscInt n = 0;
  char **names = nullptr, **values = nullptr;
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsLeftGet(nullptr, &n, &names, &values));
  std::ostringstream unused;
  PetscInt count = 0;
  for (PetscInt i = 0; i < n; ++i) {
    // Options PETSc reads only at finalize, or that only matter to the user's shell, are fine.
    const std::string nm = names[i];
    if (nm == "options_left" || nm == "log_view" || nm == "malloc_dump" || nm == "memory_view" ||
        nm.rfind("log_view", 0) == 0 || nm == "options_view" || nm == "history")
      continue;
    if (!final && IsLazyViewerOption(nm)) continue;
    unused << "  -" << nm << (values[i] ? std::string(" ") + values[i] : std::string()) << "\n";
    ++count;
  }
  PetscCall(PetscOptionsLeftRestore(nullptr, &n, &names, &values));
  PetscCheck(count == 0, comm, PETSC_ERR_ARG_WRONG,
             "%" PetscInt_FMT " option(s) were given but nothing used them (a typo, or an option of another scene):\n"
             "%sRun with -help to list the options this scene accepts.",
             count, unused.str().c_str());
  PetscFunctionReturn(0);
}

PetscErrorCode UserOptions(nlohmann::json *out) {
  char *all = nullptr;
  PetscFunctionBeginUser;
  *out = nlohmann::json::object();
  PetscCall(PetscOptionsGetAll(nullptr, &all));
  std::istringstream in(all ? all : "");
  std::string tok, key;
  while (in >> tok) {
    if (tok.size() > 1 && tok[0] == '-' && !(tok[1] >= '0' && tok[1] <= '9') && tok[1] != '.') {
      if (!key.empty()) (*out)[key] = "";
      key = tok.substr(1);
    } else if (!key.empty()) {
      (*out)[key] = tok;
      key.clear();
    }
  }
  if (!key.empty()) (*out)[key] = "";
  PetscCall(PetscFree(all));
  PetscFunctionReturn(0);
}

}  // namespace lbfe
