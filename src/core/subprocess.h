// Runs a program without a shell: fork + execvp with an argument vector, so no argument (a path
// with quotes, spaces or ';') is ever interpreted. Used for the python side of lbfe (mesh
// generation, the consolidation analysis).
#pragma once

#include <petscsys.h>

#include <string>
#include <vector>

namespace lbfe {

// Runs `argv` (argv[0] looked up on PATH unless it has a '/') on rank 0 with stdout and stderr
// into `log` (created or truncated; empty: inherited), PYTHONPATH prefixed with the checkout's
// python/ directory; *status is its exit status on every rank (127: it could not be started, 128 + n:
// killed by signal n). Collective.
PetscErrorCode RunProgram(MPI_Comm comm, const std::vector<std::string> &argv, const std::string &log, int *status);

// `python -m module args...` with the python lbfe was configured with.
PetscErrorCode RunPythonModule(MPI_Comm comm, const std::string &module, const std::vector<std::string> &args,
                               const std::string &log, int *status);

// The argument vector as one line, for messages (each argument quoted when it needs it).
std::string CommandLine(const std::vector<std::string> &argv);

}  // namespace lbfe
