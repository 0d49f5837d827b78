// `jawsim study` end to end on a two-node chain: exit status, the files, the exact
// work_precision.csv header, and one-line errors for bad study options.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <sys/wait.h>
#include <unistd.h>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace {

namespace fs = std::filesystem;

std::string read_file(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class StudyCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("jawsim_study_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  int jawsim(const std::string& args, std::string* err = nullptr) {
    const fs::path o = dir_ / "stdout.txt", e = dir_ / "stderr.txt";
    const std::string cmd = std::string("'") + JAWSIM_BINARY + "' " + args + " >'" + o.string() +
                            "' 2>'" + e.string() + "' </dev/null";
    const int status = std::system(cmd.c_str());
    if (err) *err = read_file(e);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
  std::string chain() const {
    return std::string(JAWSIM_SOURCE_ASSETS) + "/scenes/two_node_chain.json";
  }
  // The bundled two-node chain made stiff (omega_max ~ 520 rad/s): RK4's limit, 5.4 ms,
  // is then below the 10 ms frame interval, so every fixed sweep starts past its limit.
  std::string stiff_chain() const {
    auto j = nlohmann::json::parse(read_file(chain()));
    j["skin"]["lattice"]["springs"][0]["ks"] = 1e5;
    j["skin"]["lattice"]["anchors"][0]["ks"] = 1e5;
    j["skin"]["lattice"]["node_damping"] = 0.5;
    const fs::path p = dir_ / "stiff_chain.json";
    std::ofstream(p) << j.dump(2);
    return p.string();
  }
  fs::path dir_;
};

TEST_F(StudyCli, WritesTheCsvsAndTheSummary) {
  const fs::path out = dir_ / "study";
  ASSERT_EQ(jawsim("study '" + stiff_chain() + "' --out '" + out.string() +
                   "' --quick --no-charts --duration 0.2"),
            0);
  const std::string csv = read_file(out / "work_precision.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "method,adaptive,setting,error_rms_mm,error_max_mm,wall_s,force_evals,status,"
            "newton_iterations,linear_solves,factorizations");
  // The implicit methods are swept, fixed from the frame interval (10 ms here) and adaptive.
  EXPECT_NE(csv.find("\nbdf2,0,0.01,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\nbackward_euler,0,0.01,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\nbdf2,1,"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",diverged,"), std::string::npos);  // each sweep starts past its limit
  EXPECT_TRUE(fs::exists(out / "stability.csv"));
  EXPECT_FALSE(fs::exists(out / "scaling.csv"));  // no face: skipped, and said so
  const auto summary = nlohmann::json::parse(read_file(out / "study_summary.json"));
  EXPECT_GT(summary["spectrum"]["omega_max_rad_s"].get<double>(), 0.0);
  EXPECT_TRUE(summary["stability"]["limits"].contains("rk4"));
  // L-stable: no failure up to 4 frame intervals on the stiff chain (h omega_max ~ 21),
  // where RK4 fails at h omega_max ~ 2.8.
  for (const char* m : {"backward_euler", "bdf2"}) {
    const auto& l = summary["stability"]["limits"][m];
    EXPECT_NEAR(l["no_failure_up_to_frame_intervals"].get<double>(), 4.0, 1e-9) << m;
    EXPECT_TRUE(l["theory_unbounded"].get<bool>()) << m;
  }
  EXPECT_TRUE(summary["work_precision"]["at_equal_error"][0]["methods"].contains("bdf2"));
  EXPECT_TRUE(summary["work_precision"]["reference"].contains("change_rms_mm"));
  EXPECT_EQ(summary["charts"], "skipped (--no-charts)");
  EXPECT_NE(summary["scaling"]["status"].get<std::string>().find("skipped"), std::string::npos);
}

TEST_F(StudyCli, BadOptionsAreInvalidInput) {
  std::string err;
  EXPECT_EQ(
      jawsim("study '" + chain() + "' --out '" + (dir_ / "a").string() + "' --mesh huge", &err), 2);
  EXPECT_NE(err.find("--mesh"), std::string::npos) << err;
  EXPECT_EQ(
      jawsim("study '" + chain() + "' --out '" + (dir_ / "b").string() + "' --mesh fine", &err),
      2);  // no skin.face to swap the mesh of
  EXPECT_NE(err.find("skin.face"), std::string::npos) << err;
  EXPECT_EQ(
      jawsim("study '" + chain() + "' --out '" + (dir_ / "c").string() + "' --repeats 0", &err), 2);
  EXPECT_FALSE(fs::exists(dir_ / "c"));
}

}  // namespace
