// Child processes of the sweep (POSIX fork/exec, no shell): a run of
// skygraph_solve with its output files, GNU parallel, sbatch, and programs
// whose output is read back (skygraph_solve --helpxml, sbatch --parsable).
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

#include "core/status.h"

namespace skygraph::sweep {

// What a child gets: its command line, working directory and standard files
// ("" keeps the parent's; stdout/stderr files are created or truncated).
struct ChildSpec {
  std::vector<std::string> argv;  // argv[0] is the program: a path, or a name looked up in PATH
  std::string cwd;
  std::string stdin_path;
  std::string stdout_path;
  std::string stderr_path;
};

// How a child ended.
struct ChildExit {
  bool exited = false;     // ended by exit(): exit_status holds its status
  int exit_status = -1;
  int signal = 0;          // ended by this signal (a crash: SIGSEGV, SIGABRT, ...)
  double seconds = 0.0;    // wall time from Spawn to its end (set by the caller, which knows when it spawned)
  long max_rss_kb = 0;     // peak resident set size (getrusage ru_maxrss)
  // The status a shell would report: the exit status, or 128 + the signal.
  int ShellStatus() const { return exited ? exit_status : 128 + signal; }
  std::string Describe() const;  // "exit status 1", "killed by signal 11 (Segmentation fault)"
};

// Starts a child. A program that cannot be executed ends the child with
// status 127 and a message on its stderr (as a shell does).
Result<pid_t> Spawn(const ChildSpec& spec);

// Waits for the child *pid (-1: any child); *pid receives the one that ended.
Result<ChildExit> WaitChild(pid_t* pid);

// Runs a child to its end, its stdout and stderr captured.
struct Captured {
  ChildExit exit;
  std::string out;
  std::string err;
};
Result<Captured> RunCaptured(const std::vector<std::string>& argv, const std::string& cwd = "");

double MonotonicSeconds();

// The program's path: name itself when it holds a '/', else the first
// executable PATH entry ("" when none).
std::string FindProgram(const std::string& name);

// The text quoted for a POSIX shell: 'a b' -> "'a b'", it's -> 'it'\''s'.
std::string ShellQuote(const std::string& text);

// The last lines of a text file, at most max_lines lines and max_chars characters.
std::string TailOfFile(const std::string& path, int max_lines, size_t max_chars);

// Writes text to path.tmp and renames it to path: a reader (--collect while
// runs end) sees the old file or the new one, never half of one.
Status WriteFileAtomically(const std::string& path, const std::string& text);

// The host name (gethostname), "" when unknown.
std::string HostName();

// path made absolute against base (itself when already absolute), with "."
// components, repeated and trailing slashes removed (".." kept: a component
// may be a symbolic link).
std::string AbsolutePath(const std::string& path, const std::string& base);
std::string CurrentDir();

}  // namespace skygraph::sweep
