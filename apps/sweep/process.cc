#include "apps/sweep/process.h"

#include <fcntl.h>
#include <limits.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <sstream>

#include "core/file_util.h"

namespace skygraph::sweep {
namespace {

// Writes a message on fd 2 with async-signal-safe calls only (between fork and exec).
void ChildError(const char* what, const char* arg) {
  const char* parts[] = {"skygraph_sweep: ", what, arg, ": ", std::strerror(errno), "\n"};
  for (const char* p : parts) {
    if (write(2, p, std::strlen(p)) < 0) return;
  }
}

// Opens path on fd target in the child; false (message written) when it cannot.
bool Redirect(const std::string& path, int target, int flags) {
  if (path.empty()) return true;
  const int fd = open(path.c_str(), flags, 0644);
  if (fd < 0) {
    ChildError("cannot open ", path.c_str());
    return false;
  }
  if (dup2(fd, target) < 0) return false;
  close(fd);
  return true;
}

std::string ReadFd(int fd) {
  std::string out;
  char buffer[4096];
  for (;;) {
    const ssize_t n = read(fd, buffer, sizeof(buffer));
    if (n > 0) {
      out.append(buffer, static_cast<size_t>(n));
    } else if (n == 0 || errno != EINTR) {
      break;
    }
  }
  return out;
}

}  // namespace

std::string ChildExit::Describe() const {
  if (exited) return "exit status " + std::to_string(exit_status);
  const char* name = strsignal(signal);
  return "killed by signal " + std::to_string(signal) + (name != nullptr ? std::string(" (") + name + ")" : "");
}

Result<pid_t> Spawn(const ChildSpec& spec) {
  if (spec.argv.empty()) return Result<pid_t>::Error("no program to start");
  const std::string program = FindProgram(spec.argv[0]);
  // Everything the child needs is made before fork (only exec-safe calls after it).
  std::vector<char*> argv;
  for (const std::string& a : spec.argv) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const std::string exec_path = program.empty() ? spec.argv[0] : program;
  const pid_t pid = fork();
  if (pid < 0) return Result<pid_t>::Error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    if (!spec.cwd.empty() && chdir(spec.cwd.c_str()) != 0) {
      ChildError("cannot enter ", spec.cwd.c_str());
      _exit(127);
    }
    if (!Redirect(spec.stdin_path, 0, O_RDONLY) || !Redirect(spec.stdout_path, 1, O_WRONLY | O_CREAT | O_TRUNC) ||
        !Redirect(spec.stderr_path, 2, O_WRONLY | O_CREAT | O_TRUNC)) {
      _exit(127);
    }
    execv(exec_path.c_str(), argv.data());
    ChildError("cannot execute ", exec_path.c_str());
    _exit(127);
  }
  return pid;
}

Result<ChildExit> WaitChild(pid_t* pid) {
  int status = 0;
  struct rusage usage {};
  pid_t ended;
  do {
    ended = wait4(*pid, &status, 0, &usage);
  } while (ended < 0 && errno == EINTR);
  if (ended < 0) return Result<ChildExit>::Error(std::string("wait: ") + std::strerror(errno));
  *pid = ended;
  ChildExit e;
  e.exited = WIFEXITED(status);
  e.exit_status = e.exited ? WEXITSTATUS(status) : -1;
  e.signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
  e.max_rss_kb = usage.ru_maxrss;
  return e;
}

Result<Captured> RunCaptured(const std::vector<std::string>& argv, const std::string& cwd) {
  // The child's stdout and stderr go to two temporary files, read back after
  // it ended (no pipe that a chatty child could fill while we wait).
  char out_name[] = "/tmp/skygraph_sweep_out_XXXXXX";
  char err_name[] = "/tmp/skygraph_sweep_err_XXXXXX";
  const int out_fd = mkstemp(out_name);
  const int err_fd = mkstemp(err_name);
  if (out_fd < 0 || err_fd < 0) {
    if (out_fd >= 0) close(out_fd), unlink(out_name);
    if (err_fd >= 0) close(err_fd), unlink(err_name);
    return Result<Captured>::Error(std::string("cannot create a temporary file: ") + std::strerror(errno));
  }
  ChildSpec spec;
  spec.argv = argv;
  spec.cwd = cwd;
  spec.stdout_path = out_name;
  spec.stderr_path = err_name;
  const double start = MonotonicSeconds();
  Result<pid_t> pid = Spawn(spec);
  Result<ChildExit> exit = pid.ok() ? WaitChild(&pid.value()) : Result<ChildExit>(pid.status());
  Captured c;
  if (exit.ok()) {
    c.exit = exit.value();
    c.exit.seconds = MonotonicSeconds() - start;
    lseek(out_fd, 0, SEEK_SET);
    lseek(err_fd, 0, SEEK_SET);
    c.out = ReadFd(out_fd);
    c.err = ReadFd(err_fd);
  }
  close(out_fd);
  close(err_fd);
  unlink(out_name);
  unlink(err_name);
  if (!exit.ok()) return exit.status();
  return c;
}

double MonotonicSeconds() {
  struct timespec ts {};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::string FindProgram(const std::string& name) {
  if (name.empty()) return "";
  if (name.find('/') != std::string::npos) return access(name.c_str(), X_OK) == 0 ? name : "";
  const char* path = std::getenv("PATH");
  for (const std::string& dir : SplitList(path != nullptr ? path : "/usr/local/bin:/usr/bin:/bin", ':')) {
    const std::string candidate = dir + "/" + name;
    struct stat st {};
    if (stat(candidate.c_str(), &st) == 0 && S_ISREG(st.st_mode) && access(candidate.c_str(), X_OK) == 0) {
      return candidate;
    }
  }
  return "";
}

std::string ShellQuote(const std::string& text) {
  std::string out = "'";
  for (const char c : text) {
    if (c == '\'') out += "'\\''";
    else out += c;
  }
  return out + "'";
}

std::string TailOfFile(const std::string& path, int max_lines, size_t max_chars) {
  std::vector<std::string> lines;
  std::istringstream in(ReadWholeFile(path));
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  while (!lines.empty() && lines.back().empty()) lines.pop_back();
  std::string tail;
  const size_t first = lines.size() > static_cast<size_t>(max_lines) ? lines.size() - max_lines : 0;
  for (size_t i = first; i < lines.size(); ++i) tail += (i > first ? "\n" : "") + lines[i];
  if (tail.size() > max_chars) tail = tail.substr(tail.size() - max_chars);
  return tail;
}

Status WriteFileAtomically(const std::string& path, const std::string& text) {
  auto f = OutputFile::Open(path + ".tmp");
  if (!f.ok()) return f.status();
  std::fputs(text.c_str(), f.value()->get());
  const Status st = f.value()->Close();
  if (!st.ok()) return st;
  if (std::rename((path + ".tmp").c_str(), path.c_str()) != 0) {
    return Status::Error(path + ": cannot write: " + std::strerror(errno));
  }
  return Status::Ok();
}

std::string HostName() {
  char name[HOST_NAME_MAX + 1] = {0};
  if (gethostname(name, sizeof(name) - 1) != 0) return "";
  return name;
}

std::string AbsolutePath(const std::string& path, const std::string& base) {
  const std::string joined = !path.empty() && path[0] == '/' ? path : base + "/" + path;
  // ".." is kept: a component may be a symbolic link (../shared is one).
  std::vector<std::string> parts;
  for (const std::string& p : SplitList(joined, '/')) {
    if (p != ".") parts.push_back(p);
  }
  std::string out;
  for (const std::string& p : parts) out += "/" + p;
  return out.empty() ? "/" : out;
}

std::string CurrentDir() {
  char buffer[PATH_MAX];
  return getcwd(buffer, sizeof(buffer)) != nullptr ? std::string(buffer) : std::string(".");
}

}  // namespace skygraph::sweep
