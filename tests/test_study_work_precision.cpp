// The study's work-precision sweep on the inline one-node oscillator: the fixed-step
// error slopes are the methods' orders, a diverged run is listed with its status, the
// CSV header is exact; and the pieces it is built from (trajectory error, log-log fit,
// cost at a target error) against hand-made data.

#include "jawsim/scene/scene.hpp"
#include "jawsim/study/loglog.hpp"
#include "jawsim/study/trajectory.hpp"
#include "jawsim/study/work_precision.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace jawsim {
namespace {

using nlohmann::json;

// m = 1 kg on k = 4 pi^2 N/m (period 1 s), lightly damped, from x0 = 0.1 m; 2 s at 10 fps.
Scene oscillator() {
  const double k = 4.0 * M_PI * M_PI;
  const json j = {
      {"duration_s", 2.0},
      {"fps", 10},
      {"skin",
       {{"lattice",
         {{"nodes", {{{"x", {0.1, 0.0, 0.0}}, {"mass_kg", 1.0}}}},
          {"springs", json::array()},
          {"anchors",
           {{{"node", 0}, {"body", "world"}, {"point", {0, 0, 0}}, {"ks", k}, {"rest_m", 0.0}}}},
          {"node_damping", 0.2}}}}}};
  return parse_scene(j.dump(), "oscillator.json");
}

WorkPrecisionConfig fixed_only_config() {
  WorkPrecisionConfig c;
  c.steps_per_frame[Method::kEuler] = {1, 100, 200, 400, 800};  // n = 1: h omega = 0.63
  c.steps_per_frame[Method::kMidpoint] = {10, 20, 40, 80};
  c.steps_per_frame[Method::kRk4] = {2, 4, 8, 16};
  c.steps_per_frame[Method::kBackwardEuler] = {8, 16, 32, 64};  // h omega 0.08 .. 0.01
  c.steps_per_frame[Method::kBdf2] = {4, 8, 16, 32};
  c.rtols = {1e-4, 1e-6};
  c.reference_steps_per_frame = 1000;
  c.repeats = 1;
  return c;
}

class OscillatorWorkPrecision : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    study_ = new WorkPrecisionStudy(run_work_precision(oscillator(), fixed_only_config()));
  }
  static void TearDownTestSuite() { delete study_; }
  static WorkPrecisionStudy* study_;
};
WorkPrecisionStudy* OscillatorWorkPrecision::study_ = nullptr;

TEST_F(OscillatorWorkPrecision, FixedStepSlopesAreTheOrders) {
  for (const auto& [method, order] : {std::pair{"euler", 1.0},
                                      {"midpoint", 2.0},
                                      {"rk4", 4.0},
                                      {"backward_euler", 1.0},
                                      {"bdf2", 2.0}}) {
    const OrderFit fit = fitted_order(study_->rows, method);
    EXPECT_GE(fit.points, 4) << method;
    EXPECT_NEAR(fit.order, order, 0.3) << method;
  }
  // The reference is far more accurate than any run plotted.
  for (const WorkPrecisionRow& r : study_->rows) {
    if (r.ok()) {
      EXPECT_GT(r.error_rms_mm, 100.0 * study_->reference.change_rms_mm);
    }
  }
}

TEST_F(OscillatorWorkPrecision, DivergedRunIsInTheCsvWithItsStatus) {
  const std::string path = ::testing::TempDir() + "work_precision_test.csv";
  write_work_precision_csv(study_->rows, path);
  std::ifstream in(path);
  std::string header, line;
  std::getline(in, header);
  // The contract's eight columns first, the implicit methods' work after them.
  EXPECT_EQ(header,
            "method,adaptive,setting,error_rms_mm,error_max_mm,wall_s,force_evals,status,"
            "newton_iterations,linear_solves,factorizations");
  EXPECT_EQ(header, kWorkPrecisionHeader);
  int rows = 0;
  bool found = false;
  while (std::getline(in, line)) {
    ++rows;
    // Euler at h = 0.1 s: |R|^2 = 1 + 0.4 per step, past the divergence radius in 2 s.
    if (line.rfind("euler,0,0.1,", 0) == 0) {
      found = true;
      EXPECT_NE(line.find(",diverged"), std::string::npos) << line;
      EXPECT_NE(line.find(",nan,nan,"), std::string::npos) << line;
    }
  }
  EXPECT_TRUE(found);
  EXPECT_EQ(rows, static_cast<int>(study_->rows.size()));
  EXPECT_EQ(rows, 5 + 4 + 4 + 4 + 4 + 5 * 2);  // every run listed, adaptive ones too
  std::remove(path.c_str());
}

TEST_F(OscillatorWorkPrecision, ImplicitRowsCountTheirNewtonWork) {
  int implicit_rows = 0;
  for (const WorkPrecisionRow& r : study_->rows) {
    const bool implicit = r.method == "backward_euler" || r.method == "bdf2";
    if (!implicit) {
      EXPECT_EQ(r.newton_iterations + r.linear_solves + r.factorizations, 0) << r.method;
      continue;
    }
    ASSERT_TRUE(r.ok()) << r.method << " " << r.setting << ": " << r.reason;
    ++implicit_rows;
    // At least one Newton iteration per step, each with a solve, and a first factorization;
    // every iteration evaluates the forces at least once.
    EXPECT_GE(r.newton_iterations, r.steps) << r.method << " " << r.setting;
    EXPECT_GE(r.linear_solves, r.newton_iterations) << r.method;
    EXPECT_GE(r.factorizations, 1) << r.method;
    EXPECT_LE(r.factorizations, r.newton_iterations) << r.method;
    EXPECT_GE(r.force_evals, r.newton_iterations) << r.method;
  }
  EXPECT_EQ(implicit_rows, 4 + 4 + 2 * 2);
  // The CSV carries the three counts at the end of each row.
  const std::string path = ::testing::TempDir() + "work_precision_newton.csv";
  write_work_precision_csv(study_->rows, path);
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  bool seen = false;
  while (std::getline(in, line)) {
    if (line.rfind("bdf2,0,", 0) != 0) continue;
    seen = true;
    const std::size_t status = line.find(",ok,");
    ASSERT_NE(status, std::string::npos) << line;
    long long it = 0, solves = 0, factors = 0;
    ASSERT_EQ(std::sscanf(line.c_str() + status + 4, "%lld,%lld,%lld", &it, &solves, &factors), 3)
        << line;
    EXPECT_GT(it, 0);
    EXPECT_GE(solves, it);
    EXPECT_GT(factors, 0);
  }
  EXPECT_TRUE(seen);
  std::remove(path.c_str());
}

TEST(Trajectory, ErrorIsRmsOverNodesAndFramesAfterTheFirst) {
  Trajectory a, b;
  for (int k = 0; k < 3; ++k) {
    a.x_W.push_back(Eigen::VectorXd::Zero(6));
    b.x_W.push_back(Eigen::VectorXd::Zero(6));
  }
  b.x_W[0][0] = 5.0;  // frame 0 is not compared
  b.x_W[1][0] = 3.0;  // node 0, frame 1: |d| = 5
  b.x_W[1][1] = 4.0;
  b.x_W[2][5] = 1.0;  // node 1, frame 2: |d| = 1
  const TrajectoryError e = trajectory_error(a, b);
  EXPECT_EQ(e.frames, 2);
  EXPECT_DOUBLE_EQ(e.max_m, 5.0);
  EXPECT_DOUBLE_EQ(e.rms_m, std::sqrt((25.0 + 1.0) / 4.0));
}

TEST(LogLog, FitRecoversAPowerLaw) {
  std::vector<double> x, y;
  for (double v : {1.0, 2.0, 5.0, 10.0}) {
    x.push_back(v);
    y.push_back(3.0 * std::pow(v, -2.5));
  }
  const LogLogFit f = fit_loglog(x, y);
  EXPECT_NEAR(f.slope, -2.5, 1e-12);
  EXPECT_NEAR(f.intercept, std::log10(3.0), 1e-12);
  EXPECT_NEAR(f.r_squared, 1.0, 1e-12);
  EXPECT_NEAR(interpolate_loglog(1.0, 1.0, 100.0, 1e-4, 10.0), 1e-2, 1e-15);
}

WorkPrecisionRow row(const char* method, double h, double err, double wall, const char* status) {
  WorkPrecisionRow r;
  r.method = method;
  r.setting = h;
  r.error_rms_mm = err;
  r.wall_s = wall;
  r.force_evals = static_cast<long long>(wall * 1000);
  r.status = status;
  return r;
}

TEST(CostAtError, InterpolatesBoundsAndReportsUnreached) {
  const std::vector<WorkPrecisionRow> rows = {
      row("euler", 4e-3, 1.0, 1.0, "ok"), row("euler", 1e-3, 0.01, 4.0, "ok"),
      row("rk4", 8e-3, NAN, 0.1, "diverged"), row("rk4", 4e-3, 1e-4, 2.0, "ok"),
      row("midpoint", 1e-3, 1.0, 1.0, "ok")};
  const CostAtError e = cost_at_error(rows, "euler", false, 0.1);
  EXPECT_EQ(e.basis, "interpolated");
  EXPECT_NEAR(e.wall_s, 2.0, 1e-12);  // halfway on log axes between (1, 1 s) and (0.01, 4 s)
  const CostAtError r = cost_at_error(rows, "rk4", false, 0.1);
  EXPECT_EQ(r.basis, "stability_limited");
  EXPECT_EQ(r.wall_s, 2.0);
  EXPECT_EQ(cost_at_error(rows, "midpoint", false, 0.1).basis, "unreached");
}

}  // namespace
}  // namespace jawsim
