// The progress bar (core/progress.h): its line, forced on into a pipe (the
// bar's format with \r redraws and a final newline), auto into a pipe
// (nothing), off (nothing); and the programs' --progress flag (stderr a
// file: on draws the simulator's bars, auto draws nothing).
#include "core/progress.h"

#include <fcntl.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace skygraph {
namespace {

// Everything the bar wrote into a pipe.
std::string DrawIntoPipe(ProgressMode mode) {
  int fds[2];
  EXPECT_EQ(::pipe(fds), 0);
  ::fcntl(fds[0], F_SETFL, O_NONBLOCK);
  std::FILE* w = ::fdopen(fds[1], "w");
  {
    ProgressOptions o;
    o.mode = mode;
    o.redraw_interval_s = 0.0;  // every update drawn
    ProgressBar bar("solve", "epochs", o, w);
    for (int i = 1; i <= 4; ++i) bar.Update(i, 4);
  }
  std::fclose(w);
  std::string out;
  char buf[4096];
  ssize_t n;
  while ((n = ::read(fds[0], buf, sizeof(buf))) > 0) out.append(buf, n);
  ::close(fds[0]);
  return out;
}

TEST(Progress, LineFormat) {
  EXPECT_EQ(ProgressBar::Format("solve", "epochs", 180, 0.5, 4.0, 20),
            "solve     [##########..........]  50%  180 epochs  45.0 epochs/s  0:04 left");
  EXPECT_EQ(ProgressBar::Format("fgo solve", "iterations", 23, -1.0, 10.0, 20),
            "fgo solve   23 iterations  2.3 iterations/s");
  EXPECT_EQ(ProgressBar::Format("sweep", "runs", 1, 1.0 / 3600.0, 1.0, 10),
            "sweep     [..........]   0%  1 runs  1.0 runs/s  59:59 left");
  EXPECT_EQ(ProgressBar::Format("scans", "scans", 0, 0.0, 0.0, 4), "scans     [....]   0%  0 scans");
}

TEST(Progress, ForcedOnIntoAPipeDrawsTheBar) {
  const std::string out = DrawIntoPipe(ProgressMode::kOn);
  ASSERT_FALSE(out.empty());
  EXPECT_EQ(out.front(), '\r');
  EXPECT_EQ(out.back(), '\n');
  EXPECT_NE(out.find("solve     [#####...............]  25%  1 epochs"), std::string::npos) << out;
  EXPECT_NE(out.find("solve     [####################] 100%  4 epochs"), std::string::npos) << out;
  EXPECT_NE(out.find("epochs/s"), std::string::npos) << out;
  EXPECT_NE(out.find(" left"), std::string::npos) << out;
}

TEST(Progress, AutoIntoAPipeAndOffDrawNothing) {
  EXPECT_EQ(DrawIntoPipe(ProgressMode::kAuto), "");
  EXPECT_EQ(DrawIntoPipe(ProgressMode::kOff), "");
}

TEST(Progress, ModeNamesAndValidation) {
  ProgressMode m = ProgressMode::kOff;
  EXPECT_TRUE(ParseProgressMode("on", &m));
  EXPECT_EQ(m, ProgressMode::kOn);
  EXPECT_FALSE(ParseProgressMode("yes", &m));
  ProgressOptions o;
  EXPECT_EQ(o.Validate(), "");
  o.width = 0;
  EXPECT_NE(o.Validate(), "");
}

// stderr of skygraph_simulate on a short open-sky log with --progress=mode.
std::string SimulateStderr(const std::string& mode) {
  const std::string out = ::testing::TempDir() + "/progress_" + mode;
  const std::string cmd = std::string(SKYGRAPH_BINARY_DIR) + "/apps/skygraph_simulate --scenario=" +
                          SKYGRAPH_SOURCE_DIR + "/config/scenarios/open_sky.flags --set=\"duration_s=30\" --out=" +
                          out + " --progress=" + mode + " > /dev/null 2> " + out + ".stderr";
  EXPECT_EQ(std::system(("rm -rf " + out + " && " + cmd).c_str()), 0) << cmd;
  std::ifstream in(out + ".stderr");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(Progress, ProgramFlagOnDrawsIntoAFileAutoDoesNot) {
  const std::string on = SimulateStderr("on");
  EXPECT_NE(on.find("\rsimulate  [####################] 100%  30 epochs"), std::string::npos) << on;
  EXPECT_NE(on.find("epochs/s"), std::string::npos) << on;
  EXPECT_EQ(SimulateStderr("auto").find('\r'), std::string::npos);
  EXPECT_EQ(SimulateStderr("off").find('\r'), std::string::npos);
}

}  // namespace
}  // namespace skygraph
