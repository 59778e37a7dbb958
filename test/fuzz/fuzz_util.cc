#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <map>

#include "test/fuzz/fuzz_target.h"

namespace skygraph::fuzz {
namespace {

std::vector<RegisteredTarget>& MutableTargets() {
  static std::vector<RegisteredTarget>* targets = new std::vector<RegisteredTarget>();
  return *targets;
}

std::map<std::string, std::string>& TempFiles() {
  static std::map<std::string, std::string>* files = new std::map<std::string, std::string>();
  return *files;
}

void RemoveTempFiles() {
  for (const auto& [suffix, path] : TempFiles()) std::remove(path.c_str());
}

std::string TempDir() {
  struct stat st;
  if (::stat("/dev/shm", &st) == 0 && S_ISDIR(st.st_mode) && ::access("/dev/shm", W_OK) == 0) return "/dev/shm";
  const char* tmp = std::getenv("TMPDIR");
  return tmp != nullptr && tmp[0] != '\0' ? tmp : "/tmp";
}

}  // namespace

bool RegisterTarget(const char* name, FuzzFunction function, bool needs_shared_data) {
  MutableTargets().push_back(RegisteredTarget{name, function, needs_shared_data});
  return true;
}

const std::vector<RegisteredTarget>& Targets() { return MutableTargets(); }

std::string WriteTempFile(const uint8_t* data, size_t size, const std::string& suffix) {
  auto& files = TempFiles();
  auto it = files.find(suffix);
  if (it == files.end()) {
    if (files.empty()) std::atexit(RemoveTempFiles);
    const std::string path = TempDir() + "/skygraph_fuzz_" + std::to_string(::getpid()) + suffix;
    it = files.emplace(suffix, path).first;
  }
  std::FILE* f = std::fopen(it->second.c_str(), "wb");
  if (f == nullptr) CheckFailed(__FILE__, __LINE__, "fopen", "cannot write " + it->second);
  if (size > 0 && std::fwrite(data, 1, size, f) != size) CheckFailed(__FILE__, __LINE__, "fwrite", it->second);
  if (std::fclose(f) != 0) CheckFailed(__FILE__, __LINE__, "fclose", it->second);
  return it->second;
}

bool PlausibleTime(int week, double tow_s) {
  return week >= 0 && week <= 11531 && tow_s >= 0.0 && tow_s < 604800.0;
}

std::string SharedDataPath(const std::string& relative) {
  return std::string(SKYGRAPH_SHARED_DATA_DIR) + "/" + relative;
}

bool FileExists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

void CheckFailed(const char* file, int line, const char* what, const std::string& detail) {
  std::fprintf(stderr, "%s:%d: fuzz check failed: %s: %s\n", file, line, what, detail.c_str());
  std::fflush(stderr);
  std::abort();
}

void CheckNamesFile(const std::string& message, const std::string& path) {
  if (message.find(path) == std::string::npos) {
    CheckFailed(__FILE__, __LINE__, "error names the file", "'" + message + "' does not name " + path);
  }
}

void CheckNamesFileLine(const std::string& message, const std::string& path) {
  const std::string prefix = path + ":";
  for (size_t at = message.find(prefix); at != std::string::npos; at = message.find(prefix, at + 1)) {
    const size_t digit = at + prefix.size();
    if (digit < message.size() && message[digit] >= '0' && message[digit] <= '9') return;
  }
  CheckFailed(__FILE__, __LINE__, "error names file and line", "'" + message + "' has no " + path + ":<line>");
}

}  // namespace skygraph::fuzz
