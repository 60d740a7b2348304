// CSV time series (one row per sample), written by rank 0 and flushed after every row, so a run
// that stops early keeps every complete row. The header names the columns with their units.
#pragma once

#include <petscsys.h>

#include <cstdio>
#include <string>
#include <vector>

namespace lbfe {

class TimeSeries {
 public:
  TimeSeries() = default;
  ~TimeSeries();
  TimeSeries(const TimeSeries &) = delete;
  TimeSeries &operator=(const TimeSeries &) = delete;

  PetscErrorCode Open(MPI_Comm comm, const std::string &path, const std::vector<std::string> &columns);
  PetscErrorCode Append(const std::vector<double> &row);
  PetscErrorCode Close();

 private:
  FILE *fp_ = nullptr;
  size_t ncol_ = 0;
  std::string path_;
};

}  // namespace lbfe
