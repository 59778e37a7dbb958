// Fuzz targets of the readers (docs/robustness.md, "Fuzzing").
//
// Each test/fuzz/fuzz_<name>.cc defines its entry with
//   SKYGRAPH_FUZZ_TARGET(name) { ... return 0; }
// which becomes
//   - with SKYGRAPH_LIBFUZZER (the clang build of SKYGRAPH_FUZZ=ON): the
//     libFuzzer entry LLVMFuzzerTestOneInput of the executable fuzz_<name>;
//   - otherwise: a function registered under "name" that fuzz_regression_test
//     runs on every committed input of test/fuzz/fuzz_<name>/ (normal builds,
//     any compiler, so every ctest run replays the regression inputs).
// An entry checks the reader's promises (an error names the file, what was
// read is finite, ...) with FUZZ_CHECK, which aborts: libFuzzer reports it
// as a crash with the input, the regression test dies with the message.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace skygraph::fuzz {

using FuzzFunction = int (*)(const uint8_t* data, size_t size);

struct RegisteredTarget {
  std::string name;
  FuzzFunction function = nullptr;
  bool needs_shared_data = false;  // reads a fixed file of ../shared/data (see SharedDataPath)
};

// Registers a target for the regression test; returns true.
bool RegisterTarget(const char* name, FuzzFunction function, bool needs_shared_data);
// Every registered target, in registration order.
const std::vector<RegisteredTarget>& Targets();

// Writes data to this process's temporary file for the given suffix (one
// file per suffix, overwritten on each call, removed at exit) and returns its
// path. Uses /dev/shm when present (no disk traffic), else $TMPDIR or /tmp.
std::string WriteTempFile(const uint8_t* data, size_t size, const std::string& suffix);

// A time a reader returned lies in the weeks readers accept (0 to kMaxGpsWeek + 1).
bool PlausibleTime(int week, double tow_s);

// "<shared data dir>/<relative>" (the directory CMake found, SKYGRAPH_SHARED_DATA_DIR).
std::string SharedDataPath(const std::string& relative);
bool FileExists(const std::string& path);

// Aborts with "fuzz check failed: <what>: <detail>" on stderr.
[[noreturn]] void CheckFailed(const char* file, int line, const char* what, const std::string& detail);

// A reader's error must name its file: the message contains the path.
void CheckNamesFile(const std::string& message, const std::string& path);
// A line-based reader's error must name file and line: "path:<digits>: ..." somewhere.
void CheckNamesFileLine(const std::string& message, const std::string& path);

}  // namespace skygraph::fuzz

#define FUZZ_CHECK(cond, detail) \
  do {                           \
    if (!(cond)) ::skygraph::fuzz::CheckFailed(__FILE__, __LINE__, #cond, (detail)); \
  } while (0)

#if defined(SKYGRAPH_LIBFUZZER)
#define SKYGRAPH_FUZZ_TARGET_IMPL(name, needs_data)                                                        \
  static int SkygraphFuzz_##name(const uint8_t* data, size_t size);                                       \
  extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) { return SkygraphFuzz_##name(data, size); } \
  static int SkygraphFuzz_##name(const uint8_t* data, size_t size)
#else
#define SKYGRAPH_FUZZ_TARGET_IMPL(name, needs_data)                                   \
  static int SkygraphFuzz_##name(const uint8_t* data, size_t size);                  \
  [[maybe_unused]] static const bool skygraph_fuzz_registered_##name =               \
      ::skygraph::fuzz::RegisterTarget(#name, &SkygraphFuzz_##name, needs_data);     \
  static int SkygraphFuzz_##name(const uint8_t* data, size_t size)
#endif

#define SKYGRAPH_FUZZ_TARGET(name) SKYGRAPH_FUZZ_TARGET_IMPL(name, false)
// A target that reads a fixed file of ../shared/data: the regression test
// skips it with a message when the shared data is absent.
#define SKYGRAPH_FUZZ_TARGET_SHARED_DATA(name) SKYGRAPH_FUZZ_TARGET_IMPL(name, true)
