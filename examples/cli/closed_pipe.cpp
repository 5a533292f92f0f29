// Test helper: runs a program with its standard output a pipe whose read end is
// already closed (`ase run MODEL | head -c 0`, deterministic: no reader ever exists),
// and prints how it ended. Exit status: the program's exit code, or 128 + the signal
// that killed it (141 for SIGPIPE), as a shell reports it.
//   closed_pipe PROGRAM ARGS...
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <vector>

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: closed_pipe PROGRAM ARGS...\n");
    return 2;
  }
  int fd[2];
  if (pipe(fd) != 0) {
    std::perror("closed_pipe: pipe");
    return 2;
  }
  close(fd[0]);  // no reader: every write to fd[1] fails with EPIPE (or raises SIGPIPE)
  const pid_t pid = fork();
  if (pid < 0) {
    std::perror("closed_pipe: fork");
    return 2;
  }
  if (pid == 0) {
    dup2(fd[1], 1);
    close(fd[1]);
    std::vector<char*> args(argv + 1, argv + argc);
    args.push_back(nullptr);
    execv(args[0], args.data());
    std::perror("closed_pipe: execv");
    _exit(127);
  }
  close(fd[1]);
  int st = 0;
  if (waitpid(pid, &st, 0) != pid) {
    std::perror("closed_pipe: waitpid");
    return 2;
  }
  if (WIFSIGNALED(st)) {
    std::fprintf(stderr, "closed_pipe: killed by signal %d\n", WTERMSIG(st));
    return 128 + WTERMSIG(st);
  }
  std::fprintf(stderr, "closed_pipe: exit code %d\n", WEXITSTATUS(st));
  return WEXITSTATUS(st);
}
