#include "core/subprocess.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>

namespace lbfe {

namespace {

// In the child: redirect, set PYTHONPATH, exec; never returns.
[[noreturn]] void ExecChild(const std::vector<std::string> &argv, const std::string &log) {
  if (!log.empty()) {
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0) _exit(127);
    dup2(fd, STDOUT_FILENO);
    dup2(fd, STDERR_FILENO);
    close(fd);
  }
  const int null_in = open("/dev/null", O_RDONLY);
  if (null_in >= 0) dup2(null_in, STDIN_FILENO);
  std::string path = std::string(LBFE_SOURCE_DIR) + "/python";
  if (const char *old = std::getenv("PYTHONPATH"); old && *old) path += std::string(":") + old;
  setenv("PYTHONPATH", path.c_str(), 1);
  std::vector<char *> args;
  for (const auto &a : argv) args.push_back(const_cast<char *>(a.c_str()));
  args.push_back(nullptr);
  execvp(args[0], args.data());
  _exit(127);
}

}  // namespace

std::string CommandLine(const std::vector<std::string> &argv) {
  std::string out;
  for (const auto &a : argv) {
    if (!out.empty()) out += ' ';
    const bool plain = !a.empty() && a.find_first_of(" \t'\"\\;&|<>$`*?()[]{}") == std::string::npos;
    out += plain ? a : "'" + a + "'";
  }
  return out;
}

PetscErrorCode RunProgram(MPI_Comm comm, const std::vector<std::string> &argv, const std::string &log, int *status) {
  PetscMPIInt rank;
  int st = 0;
  PetscFunctionBeginUser;
  PetscCheck(!argv.empty(), comm, PETSC_ERR_ARG_WRONG, "RunProgram: empty command");
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  if (rank == 0) {
    std::fflush(stdout);
    std::fflush(stderr);
    const pid_t pid = fork();
    if (pid == 0) ExecChild(argv, log);
    if (pid < 0) {
      st = 127;
    } else {
      int ws = 0;
      while (waitpid(pid, &ws, 0) < 0) {
      }
      st = WIFEXITED(ws) ? WEXITSTATUS(ws) : WIFSIGNALED(ws) ? 128 + WTERMSIG(ws) : 1;
    }
  }
  PetscCallMPI(MPI_Bcast(&st, 1, MPI_INT, 0, comm));
  *status = st;
  PetscFunctionReturn(0);
}

PetscErrorCode RunPythonModule(MPI_Comm comm, const std::string &module, const std::vector<std::string> &args,
                               const std::string &log, int *status) {
  std::vector<std::string> argv = {LBFE_PYTHON, "-m", module};
  PetscFunctionBeginUser;
  argv.insert(argv.end(), args.begin(), args.end());
  PetscCall(RunProgram(comm, argv, log, status));
  PetscFunctionReturn(0);
}

}  // namespace lbfe
