// Replays the committed inputs of every fuzz target (test/fuzz/fuzz_<name>/:
// the seeds the project wrote and every input a fuzzer found a fault with)
// through the target's entry, in the normal build with the normal compiler.
// A broken reader promise aborts the test (FUZZ_CHECK); a crash fails it.
#include <dirent.h>
#include <sys/stat.h>

#include <algorithm>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "test/fuzz/fuzz_target.h"

namespace skygraph::fuzz {
namespace {

const std::string kFuzzDir = std::string(SKYGRAPH_SOURCE_DIR) + "/test/fuzz";

std::vector<std::string> ListDir(const std::string& dir, bool want_dirs) {
  std::vector<std::string> out;
  DIR* d = ::opendir(dir.c_str());
  if (d == nullptr) return out;
  while (const dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    if (name == "." || name == "..") continue;
    struct stat st;
    if (::stat((dir + "/" + name).c_str(), &st) != 0) continue;
    if (S_ISDIR(st.st_mode) == want_dirs) out.push_back(name);
  }
  ::closedir(d);
  std::sort(out.begin(), out.end());
  return out;
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Every fuzz_<name>.cc target is registered and has its corpus folder, and
// every corpus folder belongs to a target.
TEST(FuzzRegression, EveryTargetHasItsCorpusFolder) {
  std::set<std::string> registered, folders;
  for (const RegisteredTarget& t : Targets()) registered.insert("fuzz_" + t.name);
  for (const std::string& d : ListDir(kFuzzDir, true)) folders.insert(d);
  std::set<std::string> sources;
  for (const std::string& f : ListDir(kFuzzDir, false)) {
    if (f.rfind("fuzz_", 0) == 0 && f.size() > 3 && f.substr(f.size() - 3) == ".cc" && f != "fuzz_util.cc" &&
        f != "fuzz_regression_test.cc") {
      sources.insert(f.substr(0, f.size() - 3));
    }
  }
  EXPECT_GE(registered.size(), 13u);
  EXPECT_EQ(registered, sources) << "a fuzz_<name>.cc is not linked into the regression test";
  EXPECT_EQ(registered, folders) << "every target needs test/fuzz/fuzz_<name>/ (its seeds and regression inputs)";
}

TEST(FuzzRegression, CommittedInputsPass) {
  int replayed = 0;
  for (const RegisteredTarget& t : Targets()) {
    const std::string dir = kFuzzDir + "/fuzz_" + t.name;
    if (t.needs_shared_data && !FileExists(SharedDataPath("gnss"))) {
      std::printf("fuzz_%s: skipped, shared data not found: %s\n", t.name.c_str(), SharedDataPath("gnss").c_str());
      continue;
    }
    const std::vector<std::string> inputs = ListDir(dir, false);
    EXPECT_FALSE(inputs.empty()) << dir << " holds no input";
    for (const std::string& name : inputs) {
      SCOPED_TRACE(dir + "/" + name);
      const std::string bytes = ReadAll(dir + "/" + name);
      EXPECT_EQ(t.function(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()), 0);
      ++replayed;
    }
  }
  std::printf("replayed %d inputs of %zu targets\n", replayed, Targets().size());
  EXPECT_GT(replayed, 0);
}

}  // namespace
}  // namespace skygraph::fuzz
