// Runs the real gs-tsp binary on TSPLIB files written here and checks its tours against the
// exact optimum (Held–Karp) and its errors on malformed files.

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "exact_solvers.h"
#include "gs/planner/tsp/tsplib.h"

namespace gs::planner::tsp {
namespace {

namespace fs = std::filesystem;

struct RunResult {
  int exit_code = -1;
  std::string out;
};

class GsTspTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // GS_BIN_DIR, else the folder of this test binary (tests and tools share build/bin).
    const char* bin = std::getenv("GS_BIN_DIR");
    std::error_code ec;
    const fs::path dir = bin ? fs::path(bin) : fs::read_symlink("/proc/self/exe", ec).parent_path();
    binary_ = dir / "gs-tsp";
    if (!fs::exists(binary_)) GTEST_SKIP() << binary_ << " not built";
    dir_ = fs::temp_directory_path() /
           ("gs_tsp_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
  }
  fs::path write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p;
  }
  RunResult run(const std::string& args, bool merge_stderr = false) {
    // Streamed rather than concatenated: GCC 12 warns (-Wrestrict) on the operator+ chain.
    std::ostringstream command;
    command << binary_.string() << ' ' << args << (merge_stderr ? " 2>&1" : " 2>/dev/null");
    const std::string cmd = command.str();
    RunResult r;
    FILE* pipe = popen(cmd.c_str(), "r");
    if (!pipe) return r;
    std::array<char, 4096> buf{};
    std::size_t got = 0;
    while ((got = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) r.out.append(buf.data(), got);
    const int status = pclose(pipe);
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
  }
  fs::path binary_, dir_;
};

std::string explicitFile(const CostMatrix& c, bool atsp) {
  std::ostringstream s;
  s << "NAME: t\nTYPE: " << (atsp ? "ATSP" : "TSP") << "\nDIMENSION: " << c.size()
    << "\nEDGE_WEIGHT_TYPE: EXPLICIT\nEDGE_WEIGHT_FORMAT: FULL_MATRIX\nEDGE_WEIGHT_SECTION\n";
  for (int i = 0; i < c.size(); ++i) {
    for (int j = 0; j < c.size(); ++j) s << c(i, j) << " ";
    s << "\n";
  }
  s << "EOF\n";
  return s.str();
}

double commentLength(const std::string& tour_text) {
  const auto at = tour_text.find("Length = ");
  return at == std::string::npos ? -1.0 : std::stod(tour_text.substr(at + 9));
}

TEST_F(GsTspTest, SolvesSmallTspAndAtspOptimally) {
  for (int seed = 0; seed < 12; ++seed) {
    test::TestRng rng(static_cast<std::uint64_t>(seed) + 300);
    const int n = 4 + seed % 6;  // 4..9 nodes
    const bool atsp = seed % 2 == 1;
    const CostMatrix c = atsp ? test::randomAsymmetric(n, rng) : test::randomEuclidean(n, rng);
    std::string name = std::to_string(seed);
    name += ".tsp";
    const fs::path file = write(name, explicitFile(c, atsp));
    const RunResult r = run(file.string() + " --seed 3 --iterations 50");
    ASSERT_EQ(r.exit_code, 0) << r.out;
    const TsplibProblem tour = parseTsplib(r.out);
    ASSERT_EQ(tour.type, TsplibType::kTour);
    ASSERT_EQ(static_cast<int>(tour.tour.size()), n);
    double cost = 0.0;
    for (int i = 0; i < n; ++i) cost += c(tour.tour[i], tour.tour[(i + 1) % n]);
    EXPECT_DOUBLE_EQ(commentLength(r.out), cost);
    EXPECT_DOUBLE_EQ(cost, test::heldKarp(c, 0, true)) << "seed " << seed;
  }
}

TEST_F(GsTspTest, Euc2dFileAndDeterminismPerSeed) {
  std::ostringstream s;
  s << "NAME: rnd\nTYPE: TSP\nDIMENSION: 120\nEDGE_WEIGHT_TYPE: EUC_2D\nNODE_COORD_SECTION\n";
  test::TestRng rng(5);
  for (int i = 1; i <= 120; ++i)
    s << i << " " << rng.below(10000) << " " << rng.below(10000) << "\n";
  s << "EOF\n";
  const fs::path file = write("rnd.tsp", s.str());
  const RunResult a = run(file.string() + " --seed 7 --iterations 200");
  const RunResult b = run(file.string() + " --seed 7 --iterations 200");
  ASSERT_EQ(a.exit_code, 0);
  EXPECT_EQ(a.out, b.out);
  const TsplibProblem problem = parseTsplib(s.str());
  const TsplibProblem tour = parseTsplib(a.out);
  double cost = 0.0;
  for (int i = 0; i < 120; ++i) cost += problem.distance(tour.tour[i], tour.tour[(i + 1) % 120]);
  EXPECT_DOUBLE_EQ(commentLength(a.out), cost);
}

TEST_F(GsTspTest, MalformedFileFailsWithLineAndField) {
  const fs::path file = write("bad.tsp",
                              "TYPE: TSP\nDIMENSION: 3\nEDGE_WEIGHT_TYPE: EUC_2D\n"
                              "NODE_COORD_SECTION\n1 0 0\n2 1 one\n3 2 2\nEOF\n");
  const RunResult r = run(file.string(), true);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("line 6"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("NODE_COORD_SECTION"), std::string::npos) << r.out;
}

TEST_F(GsTspTest, MissingFileAndTourFileAreErrors) {
  EXPECT_EQ(run((dir_ / "nope.tsp").string()).exit_code, 2);
  const fs::path tour = write("t.tour", "TYPE: TOUR\nDIMENSION: 2\nTOUR_SECTION\n1 2 -1\nEOF\n");
  EXPECT_EQ(run(tour.string()).exit_code, 2);
  EXPECT_NE(run("", true).exit_code, 0);
}

}  // namespace
}  // namespace gs::planner::tsp
