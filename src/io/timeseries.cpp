#include "io/timeseries.h"

#include <filesystem>

#include "io/atomic_file.h"

namespace lbfe {

TimeSeries::~TimeSeries() { (void)Close(); }

PetscErrorCode TimeSeries::Open(MPI_Comm comm, const std::string &path, const std::vector<std::string> &columns) {
  PetscMPIInt rank;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  ncol_ = columns.size();
  path_ = path;
  if (rank != 0) PetscFunctionReturn(0);
  PetscCall(MakeDirectories(std::filesystem::path(path).parent_path().string()));
  fp_ = std::fopen(path.c_str(), "w");
  PetscCheck(fp_, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "Cannot write time series '%s'", path.c_str());
  for (size_t i = 0; i < columns.size(); ++i) std::fprintf(fp_, "%s%s", i ? "," : "", columns[i].c_str());
  std::fprintf(fp_, "\n");
  std::fflush(fp_);
  PetscFunctionReturn(0);
}

PetscErrorCode TimeSeries::Append(const std::vector<double> &row) {
  PetscFunctionBeginUser;
  PetscCheck(row.size() == ncol_, PETSC_COMM_SELF, PETSC_ERR_ARG_SIZ, "Time series '%s': row has %zu values, header %zu",
             path_.c_str(), row.size(), ncol_);
  if (!fp_) PetscFunctionReturn(0);
  for (size_t i = 0; i < row.size(); ++i) std::fprintf(fp_, "%s%.17g", i ? "," : "", row[i]);
  std::fprintf(fp_, "\n");
  std::fflush(fp_);
  PetscFunctionReturn(0);
}

PetscErrorCode TimeSeries::Close() {
  if (fp_) std::fclose(fp_);
  fp_ = nullptr;
  return 0;
}

}  // namespace lbfe
