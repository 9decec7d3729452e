// The binaries: uav-sim exports a scene and renders a frame; gs-eval reads them back.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;

namespace {

fs::path binDir() {
  const char* d = std::getenv("GS_BIN_DIR");
  return d != nullptr ? d : GS_TEST_BIN_DIR;
}
fs::path srcDir() {
  const char* d = std::getenv("GS_SOURCE_DIR");
  return d != nullptr ? d : GS_TEST_SOURCE_DIR;
}
int run(const std::string& cmd) { return std::system((cmd + " > /dev/null 2>&1").c_str()); }

}  // namespace

TEST(Tools, ExportRenderEvaluate) {
  const fs::path tmp = fs::temp_directory_path() / ("gs_sim_tools_" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  const std::string sim = (binDir() / "uav-sim").string();
  const std::string eval = (binDir() / "gs-eval").string();
  ASSERT_EQ(run(sim + " --export-scene courtyard " + (tmp / "c.ply").string()), 0);
  ASSERT_TRUE(fs::exists(tmp / "c.ply"));
  const std::string scenario = (srcDir() / "sim_clients/scenarios/box_small.yaml").string();
  ASSERT_EQ(run(sim + " --scenario " + scenario + " --render -5,-5,1.5,45 --out " +
                (tmp / "d.png").string()),
            0);
  EXPECT_GT(fs::file_size(tmp / "d.png"), 100u);
  const fs::path json = tmp / "r.json";
  ASSERT_EQ(
      std::system((eval + " --gt " + (tmp / "c.ply").string() + " --mesh " +
                   (tmp / "c.ply").string() + " --voxel 0.3 --radius 0.5 --json --cloud-out " +
                   (tmp / "s.pcd").string() + " > " + json.string())
                      .c_str()),
      0);
  std::stringstream text;
  text << std::ifstream(json).rdbuf();
  EXPECT_NE(text.str().find("\"coverage_pct\": 100.0"), std::string::npos) << text.str();
  EXPECT_TRUE(fs::exists(tmp / "s.pcd"));
  // Bad input: clear failure, not a crash.
  EXPECT_EQ(run(eval + " --gt /nonexistent.ply --mesh /nonexistent.ply --voxel 0.3") >> 8, 2);
  EXPECT_EQ(run(eval + " --gt " + (tmp / "c.ply").string() + " --mesh " + (tmp / "c.ply").string() +
                " --voxel 0.3 --bounds 1,2,3") >>
                8,
            2);
  EXPECT_EQ(run(sim + " --export-scene nosuchscene " + (tmp / "x.ply").string()) >> 8, 2);
  fs::remove_all(tmp);
}
