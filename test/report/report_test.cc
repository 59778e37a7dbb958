// report.html end to end (apps/report/, skygraph_report, --report): the
// bus-stop experiment (60 s) with --exclusion_sweep --report; Table II of
// the page equals summary.json, Table III (exclusion.csv) is sorted and its
// "none" row is wls_esf; the page fetches nothing; skygraph_report rewrites
// it from the run directory; a bad run directory is a clear error; and a
// browser is the test: headless Chromium renders it (the screenshot is not
// blank: many distinct colours) and its DOM holds the tables and the
// expected number of charts and skyplots. Skipped with a message where
// Chromium is absent.
#include <png.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace {

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

size_t Count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

// The cells of the table row whose first cell is `name` (<td class="name">).
std::vector<std::string> RowCells(const std::string& html, const std::string& name, size_t from = 0) {
  std::vector<std::string> cells;
  const size_t start = html.find("<td class=\"name\">" + name + "</td>", from);
  if (start == std::string::npos) return cells;
  const size_t end = html.find("</tr>", start);
  for (size_t p = html.find("<td", start); p != std::string::npos && p < end; p = html.find("<td", p + 1)) {
    const size_t a = html.find('>', p) + 1, b = html.find("</td>", a);
    cells.push_back(html.substr(a, b - a));
  }
  return cells;
}

// One run per process: ctest runs each case as its own process, in parallel.
std::string Out() { return ::testing::TempDir() + "/report_busstop_" + std::to_string(::getpid()); }
std::string Bin(const std::string& program) { return std::string(SKYGRAPH_BINARY_DIR) + "/apps/" + program; }

class Report : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::string out = Out();
    ASSERT_EQ(std::system(("rm -rf " + out).c_str()), 0);
    const std::string cmd = Bin("skygraph_experiment") + " --flagfile=" + SKYGRAPH_SOURCE_DIR +
                            "/config/experiments/busstop.flags --scenario=" + SKYGRAPH_SOURCE_DIR +
                            "/config/scenarios/busstop_static.flags --set=\"duration_s=60|lidar_azimuth_step_deg=1\" "
                            "--exclusion_sweep --report --out=" + out + " > " + out + ".stdout 2> " + out + ".stderr";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << ReadAll(out + ".stdout") << ReadAll(out + ".stderr");
  }
  static nlohmann::json Summary() { return nlohmann::json::parse(ReadAll(Out() + "/summary.json")); }
};

TEST_F(Report, TableTwoEqualsSummaryJson) {
  const std::string html = ReadAll(Out() + "/report.html");
  ASSERT_NE(html.find("Table II"), std::string::npos);
  const auto summary = Summary();
  ASSERT_GE(summary["modes"].size(), 6u);  // busstop.flags: snapshot and graph modes, three NLOS sources
  char buf[32];
  for (const auto& [mode, m] : summary["modes"].items()) {
    const std::vector<std::string> cells = RowCells(html, mode);
    ASSERT_EQ(cells.size(), 14u) << mode;
    EXPECT_EQ(cells[1], std::to_string(m["epochs"].get<int>())) << mode;
    std::snprintf(buf, sizeof(buf), "%.1f %%", 100.0 * m["availability"].get<double>());
    EXPECT_EQ(cells[2], buf) << mode;
    const auto& e = m["error_3d_m"];
    for (const auto& [col, key] : std::vector<std::pair<int, std::string>>{{3, "mean"}, {4, "std"}, {5, "rms"}, {6, "p95"}}) {
      std::snprintf(buf, sizeof(buf), "%.2f", e[key].get<double>());
      EXPECT_EQ(cells[col], buf) << mode << " " << key;
    }
    std::snprintf(buf, sizeof(buf), "%.2f", m["error_h_m"]["rms"].get<double>());
    EXPECT_EQ(cells[7], buf) << mode << " horizontal RMS";
    std::snprintf(buf, sizeof(buf), "%.1f %%", m["pct_3d_below_15m"].get<double>());
    EXPECT_EQ(cells[9], buf) << mode;
    // NLOS precision and recall on the LiDAR rows (experiment.json), blank elsewhere.
    const std::string name = mode;  // a lambda cannot capture a structured binding before C++20 (clang)
    const auto ends = [&name](const std::string& tail) {
      return name.size() > tail.size() && name.compare(name.size() - tail.size(), tail.size(), tail) == 0;
    };
    const bool lidar = ends("_paper") || ends("_geometric");
    EXPECT_EQ(cells[12].empty(), !lidar) << mode;
    if (lidar) {
      EXPECT_GE(std::stod(cells[13]), 0.9) << mode;
    }
  }
}

TEST_F(Report, TableThreeSortedWithTheLidarSet) {
  std::ifstream in(Out() + "/exclusion.csv");
  std::string line;
  std::getline(in, line);
  ASSERT_EQ(line.rfind("excluded,sats,epochs,solved,availability,truth_solved,mean_3d_m", 0), 0u) << line;
  std::vector<std::pair<std::string, double>> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    std::string x;
    while (std::getline(ls, x, ',')) f.push_back(x);
    ASSERT_GE(f.size(), 7u) << line;
    rows.emplace_back(f[0], std::stod(f[6]));
  }
  ASSERT_GE(rows.size(), 8u);  // none, every satellite seen, the LiDAR set
  for (size_t i = 1; i < rows.size(); ++i) EXPECT_LE(rows[i - 1].second, rows[i].second) << rows[i].first;
  double none = -1, lidar = -1;
  for (const auto& [name, mean] : rows) {
    if (name == "none") none = mean;
    if (name.rfind("lidar:", 0) == 0) lidar = mean;
  }
  const double wls = Summary()["modes"]["wls_esf"]["error_3d_m"]["mean"].get<double>();
  EXPECT_NEAR(none, wls, 1e-3) << "the 'none' row is wls_esf";
  ASSERT_GT(lidar, 0.0) << "no LiDAR-set row";
  EXPECT_LT(lidar, 0.7 * none) << "excluding the bus-blocked satellites beats wls_esf";
  const std::string html = ReadAll(Out() + "/report.html");
  EXPECT_NE(html.find("Table III"), std::string::npos);
  EXPECT_EQ(RowCells(html, "none", html.find("Table III")).size(), 9u);
}

TEST_F(Report, SelfContainedAndRewrittenBySkygraphReport) {
  const std::string first = ReadAll(Out() + "/report.html");
  for (const char* fetch : {"<script", "<img", "<link", "src=", "url(http", "@import", "@font-face"}) {
    EXPECT_EQ(first.find(fetch), std::string::npos) << fetch;
  }
  // The only URLs are the SVG namespace.
  EXPECT_EQ(Count(first, "http"), Count(first, "xmlns=\"http://www.w3.org/2000/svg\""));
  const std::string again = Out() + "/again.html";
  ASSERT_EQ(std::system((Bin("skygraph_report") + " --run=" + Out() + " --out=" + again + " > /dev/null").c_str()), 0);
  EXPECT_EQ(ReadAll(again), first) << "the page is a function of the run directory";
  ASSERT_EQ(std::system((Bin("skygraph_report") + " --run=" + Out() + " --out=" + again +
                         " --skyplot_epochs=1,2 > /dev/null").c_str()),
            0);
  EXPECT_EQ(Count(ReadAll(again), "<svg class=\"skyplot\""), 1u) << "both times are nearest the first epoch";
  const std::string err = Out() + ".bad";
  EXPECT_EQ(WEXITSTATUS(std::system((Bin("skygraph_report") + " --run=" + Out() + "/log > /dev/null 2> " + err).c_str())), 1);
  EXPECT_NE(ReadAll(err).find("summary.json: missing"), std::string::npos) << ReadAll(err);
  EXPECT_EQ(WEXITSTATUS(std::system((Bin("skygraph_report") + " --run=" + Out() + " --skyplots=-1 2> /dev/null").c_str())), 2);
}

TEST_F(Report, ChromiumRendersTablesAndPlots) {
  if (std::system("command -v chromium > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "chromium not installed (scripts/install_deps.sh installs it): the browser test is skipped";
  }
  const std::string profile = Out() + "_chromium_profile";
  ASSERT_EQ(std::system(("rm -rf " + profile + " && mkdir -p " + profile).c_str()), 0);
  const std::string chromium =
      "timeout 180 chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
      "--disable-background-networking --disable-component-update --disable-sync --hide-scrollbars "
      "--user-data-dir=" + profile + " --window-size=1280,2400 ";
  const std::string url = "file://" + Out() + "/report.html";
  const std::string png = Out() + "_screenshot.png", dom = Out() + "_dom.html";
  ASSERT_EQ(std::system((chromium + "--screenshot=" + png + " " + url + " > /dev/null 2>&1").c_str()), 0);
  ASSERT_EQ(std::system((chromium + "--dump-dom " + url + " > " + dom + " 2> /dev/null").c_str()), 0);

  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  ASSERT_NE(png_image_begin_read_from_file(&image, png.c_str()), 0) << png << ": " << image.message;
  image.format = PNG_FORMAT_RGB;
  std::vector<unsigned char> pixels(PNG_IMAGE_SIZE(image));
  ASSERT_NE(png_image_finish_read(&image, nullptr, pixels.data(), 0, nullptr), 0) << image.message;
  EXPECT_EQ(image.width, 1280u);
  std::set<int> colours;
  size_t white = 0;
  for (size_t i = 0; i + 2 < pixels.size(); i += 3) {
    colours.insert(pixels[i] << 16 | pixels[i + 1] << 8 | pixels[i + 2]);
    white += pixels[i] == 255 && pixels[i + 1] == 255 && pixels[i + 2] == 255;
  }
  EXPECT_GT(colours.size(), 200u) << "a blank or near-blank screenshot";
  EXPECT_LT(white, pixels.size() / 3 * 95 / 100) << "over 95 % white";

  const std::string text = ReadAll(dom);
  ASSERT_NE(text.find("Skygraph report"), std::string::npos) << "the DOM of the page";
  EXPECT_EQ(Count(text, "<table"), 3u);  // Table II, Table III, the inputs
  EXPECT_NE(text.find("Table II"), std::string::npos);
  EXPECT_NE(text.find("Table III"), std::string::npos);
  const size_t modes = Summary()["modes"].size();
  // Fig. 6: three panels per mode; the CDF, the trajectory, the top view.
  EXPECT_EQ(Count(text, "<svg class=\"chart\""), 3 * modes + 3);
  EXPECT_EQ(Count(text, "<svg class=\"skyplot\""), 4u);
  EXPECT_EQ(Count(text, "<figure class=\"plot\""), modes + 4);
}

}  // namespace
