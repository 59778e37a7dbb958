#include "apps/flags/program.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <iostream>

#include <gflags/gflags.h>
#include <glog/logging.h>

#include "core/file_util.h"

namespace skygraph::flags {
namespace {

// gflags ends the process itself: exit(1) on a parse error, exit(1) after
// --helpfull / --helpxml and the other help flags it answers. The process
// status must say what happened (2: usage error, 0: help shown), so while
// gflags runs, an exit handler turns its exit into that status.
enum class Phase { kIdle, kParsing, kHelp };
Phase g_phase = Phase::kIdle;

void ExitStatusOfGflags() {
  if (g_phase == Phase::kIdle) return;
  std::fflush(nullptr);
  std::_Exit(g_phase == Phase::kParsing ? kExitUsage : kExitOk);
}

bool BoolFlag(const char* name) {
  std::string value;
  return gflags::GetCommandLineOption(name, &value) && value == "true";
}

// Deprecated spellings: the alias's value goes to its flag (both given with
// different values is a usage error).
bool ResolveAliases(const Program& program) {
  for (const FlagGroupBase* g : program.groups) {
    for (const Alias& a : g->aliases()) {
      gflags::CommandLineFlagInfo alias, flag;
      if (!gflags::GetCommandLineFlagInfo(a.alias.c_str(), &alias) || alias.is_default) continue;
      gflags::GetCommandLineFlagInfo(a.flag.c_str(), &flag);
      if (!flag.is_default && flag.current_value != alias.current_value) {
        std::cerr << program.name << ": --" << a.alias << "=" << alias.current_value << " (deprecated alias) and --"
                  << a.flag << "=" << flag.current_value << " disagree; give --" << a.flag << " only\n";
        return false;
      }
      std::cerr << "warning: --" << a.alias << " is deprecated; use --" << a.flag << "\n";
      gflags::SetCommandLineOption(a.flag.c_str(), alias.current_value.c_str());
    }
  }
  return true;
}

}  // namespace

ParseOutcome ParseCommandLine(const Program& program, int* argc, char*** argv) {
  for (const FlagGroupBase* g : program.groups) g->Register();
  gflags::SetUsageMessage(program.purpose + "\n" + program.usage);
  static const bool hooked = std::atexit(ExitStatusOfGflags) == 0;
  CHECK(hooked);
  const std::string argv0 = (*argv)[0];
  g_phase = Phase::kParsing;
  gflags::ParseCommandLineNonHelpFlags(argc, argv, true);
  g_phase = Phase::kIdle;
  if (BoolFlag("help") || BoolFlag("helpshort")) {
    std::cout << HelpText(program);
    return ParseOutcome::kHelpShown;
  }
  if (BoolFlag("helpfull")) {
    std::cout << HelpText(program) << "\nEvery flag, by file:\n";
    gflags::SetCommandLineOption("helpfull", "false");
    gflags::ShowUsageWithFlags(argv0.c_str());
    return ParseOutcome::kHelpShown;
  }
  g_phase = Phase::kHelp;  // --helpxml, --helpon, --helpmatch, --version: gflags answers and exits
  gflags::HandleCommandLineHelpFlags();
  g_phase = Phase::kIdle;
  if (*argc > 1) {
    std::cerr << program.name << ": unexpected argument '" << (*argv)[1] << "' (flags are --name=value; see --help)\n";
    return ParseOutcome::kUsageError;
  }
  return ResolveAliases(program) ? ParseOutcome::kRun : ParseOutcome::kUsageError;
}

int RunProgram(const Program& program, int argc, char** argv, int (*run)()) {
  switch (ParseCommandLine(program, &argc, &argv)) {
    case ParseOutcome::kHelpShown: return kExitOk;
    case ParseOutcome::kUsageError: return kExitUsage;
    case ParseOutcome::kRun: break;
  }
  google::InitGoogleLogging(argv[0]);
  return run();
}

std::string HelpText(const Program& program) {
  std::string out = program.name + ": " + program.purpose + "\n\nusage:\n";
  for (const std::string& line : SplitList(program.usage, '\n')) out += "  " + line + "\n";
  out +=
      "\nexit status: 0 success; 1 bad input data (a file missing, unreadable or malformed) or an output that\n"
      "cannot be written; 2 usage error (unknown flag, bad value, missing or contradictory flags)\n";
  std::vector<const Alias*> aliases;
  for (const FlagGroupBase* g : program.groups) {
    out += "\n" + g->title() + ":\n";
    for (const FlagGroupBase::Flag& f : g->flags()) {
      const std::string value = ReadableText(f.default_value);
      out += "  --" + f.name + "=" + (value.empty() ? "\"\"" : value) + "  (" + TypeName(f.default_value) + ")\n";
      out += "      " + f.help + "\n";
    }
    for (const Alias& a : g->aliases()) aliases.push_back(&a);
  }
  if (!aliases.empty()) {
    out += "\ndeprecated aliases (still accepted):\n";
    for (const Alias* a : aliases) out += "  --" + a->alias + " = --" + a->flag + "\n";
  }
  out += "\n--flagfile=FILE reads flags from a file; --helpfull lists every flag, glog's logging flags included.\n";
  return out;
}

bool IsGiven(const std::string& name) {
  gflags::CommandLineFlagInfo info;
  return gflags::GetCommandLineFlagInfo(name.c_str(), &info) && !info.is_default;
}

std::vector<std::string> SettingLines(const std::vector<const FlagGroupBase*>& groups) {
  std::vector<std::pair<std::string, std::string>> named;
  for (const FlagGroupBase* g : groups) {
    for (size_t i = 0; i < g->flags().size(); ++i) named.emplace_back(g->flags()[i].name, GflagsText(g->Current(i)));
  }
  std::sort(named.begin(), named.end());
  std::vector<std::string> out;
  for (const auto& [name, value] : named) out.push_back("--" + name + "=" + value);
  return out;
}

std::string EffectiveFlagFile(const Program& program) {
  std::string out = "# effective settings of " + program.name + " (rerun with --flagfile=this file)\n";
  for (const FlagGroupBase* g : program.groups) {
    out += "# " + g->title() + "\n";
    for (size_t i = 0; i < g->flags().size(); ++i) {
      out += "--" + g->flags()[i].name + "=" + ReadableText(g->Current(i)) + "\n";
    }
  }
  return out;
}

Status WriteEffectiveFlagFile(const std::string& path, const Program& program) {
  auto file = OutputFile::Open(path);
  if (!file.ok()) return file.status();
  std::fputs(EffectiveFlagFile(program).c_str(), file.value()->get());
  return file.value()->Close();
}

nlohmann::ordered_json SettingsJson(const std::vector<const FlagGroupBase*>& groups) {
  nlohmann::ordered_json out = nlohmann::ordered_json::object();
  for (const FlagGroupBase* g : groups) {
    nlohmann::ordered_json& section = out[g->section()];
    for (size_t i = 0; i < g->flags().size(); ++i) {
      std::visit([&](const auto& v) { section[g->flags()[i].name] = v; }, g->Current(i));
    }
  }
  return out;
}

std::vector<const FlagGroupBase*> Concat(std::vector<const FlagGroupBase*> a,
                                         const std::vector<const FlagGroupBase*>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

}  // namespace skygraph::flags
