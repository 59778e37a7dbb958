// The command line of a program: its flag groups (its own first, then one
// per module it uses), parsing with gflags, --help grouped by module, exit
// codes, and the effective settings written next to the outputs.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "apps/flags/flag_group.h"
#include "core/status.h"

namespace skygraph::flags {

// Exit status of every program (docs/skygraph_solve.md, "exit status").
inline constexpr int kExitOk = 0;
inline constexpr int kExitBadData = 1;  // an input missing, unreadable or malformed; an output that cannot be written
inline constexpr int kExitUsage = 2;    // unknown flag, bad flag value, missing or contradictory flags

struct Program {
  std::string name;     // "skygraph_solve"
  std::string purpose;  // one line
  std::string usage;    // command lines, one per line
  std::vector<const FlagGroupBase*> groups;  // its own group first, then the modules'
};

enum class ParseOutcome { kRun, kHelpShown, kUsageError };

// Registers the program's groups, parses argv (flags and --flagfile files),
// resolves deprecated aliases, and answers --help (the program's own flags
// and its modules', no logging flags) and --helpfull (also every flag of
// glog and gflags). A gflags parse error (unknown flag, bad value, missing
// flag file) or a stray argument is a usage error: the message is on stderr.
ParseOutcome ParseCommandLine(const Program& program, int* argc, char*** argv);

// The main() of every program: ParseCommandLine (help shown: exit 0, usage
// error: exit 2), glog started, then run() (its exit status).
int RunProgram(const Program& program, int argc, char** argv, int (*run)());

// The --help text.
std::string HelpText(const Program& program);

// True when the flag was given (on the command line or in a flag file).
bool IsGiven(const std::string& name);

// "--name=value" for every flag of the groups, sorted by name, values as
// gflags writes them: the `setting` lines of the .pos headers.
std::vector<std::string> SettingLines(const std::vector<const FlagGroupBase*>& groups);

// The effective flag file (reruns the job): per group a "# title" line and
// its "--name=value" lines.
std::string EffectiveFlagFile(const Program& program);
Status WriteEffectiveFlagFile(const std::string& path, const Program& program);

// {"<section>": {"<flag>": value}} of the groups (summary.json "settings");
// numbers and booleans typed, everything else the flag's text.
nlohmann::ordered_json SettingsJson(const std::vector<const FlagGroupBase*>& groups);

// Appends the groups of b to a (a program's list from the modules' lists).
std::vector<const FlagGroupBase*> Concat(std::vector<const FlagGroupBase*> a,
                                         const std::vector<const FlagGroupBase*>& b);

}  // namespace skygraph::flags
