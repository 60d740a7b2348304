// Atomic file output: write a temporary file beside the target, then rename over it, so a crash
// leaves either the old file or the complete new one, never a truncated file.
#pragma once

#include <petscsys.h>

#include <string>

namespace lbfe {

// Writes `content` to `path` atomically (rank-local; call on one rank).
PetscErrorCode WriteFileAtomic(const std::string &path, const std::string &content);

// Creates `dir` and its parents (rank-local).
PetscErrorCode MakeDirectories(const std::string &dir);
// What is wrong with `dir` as an output directory (created if missing, then a file created in it
// and removed), or "" when it serves. Local; the caller agrees it over the ranks.
std::string OutputDirectoryProblem(const std::string &dir);

// A temporary name beside `path` for a writer that cannot go through WriteFileAtomic (HDF5);
// Commit() renames it onto `path`.
class AtomicPath {
 public:
  explicit AtomicPath(std::string path);
  const std::string &Temporary() const { return tmp_; }
  const std::string &Final() const { return path_; }
  PetscErrorCode Commit() const;

 private:
  std::string path_, tmp_;
};

}  // namespace lbfe
