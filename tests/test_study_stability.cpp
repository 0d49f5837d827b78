// The study's stability sweep on the inline one-node oscillator: the measured failure
// step of RK4 against 2 sqrt(2) / omega, and those of Euler and midpoint, which have no
// stable step undamped, against the growth they reach within the fixed time; and the
// L-stable implicit methods stable up to 4 frame intervals on a stiff one where RK4 fails.

#include "jawsim/scene/scene.hpp"
#include "jawsim/study/stability_sweep.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

namespace jawsim {
namespace {

using nlohmann::json;

Scene oscillator(double m, double k) {
  const json j = {{"duration_s", 1.0},
                  {"fps", 10},
                  {"skin",
                   {{"lattice",
                     {{"nodes", {{{"x", {0.1, 0.0, 0.0}}, {"mass_kg", m}}}},
                      {"springs", json::array()},
                      {"anchors",
                       {{{"node", 0},
                         {"body", "world"},
                         {"point", {0, 0, 0}},
                         {"ks", k},
                         {"rest_m", 0.0}}}}}}}}};
  return parse_scene(j.dump(), "oscillator.json");
}

const StabilityLimit& limit_of(const StabilityStudy& st, Method m) {
  for (const StabilityLimit& l : st.limits) {
    if (l.method == m) return l;
  }
  throw std::logic_error("no limit");
}

class OscillatorStability : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const Scene s = oscillator(1.0, 4.0);  // omega = 2 rad/s
    const LatticeSpectrum sp = lattice_spectrum(*s.skin, s.initial, AllBodyKinematics{});
    StabilityConfig c;
    study_ = new StabilityStudy(run_stability_study(s, sp, c));
  }
  static void TearDownTestSuite() { delete study_; }
  static StabilityStudy* study_;
};
StabilityStudy* OscillatorStability::study_ = nullptr;

TEST_F(OscillatorStability, Rk4FailsWithin5PercentOf2Sqrt2OverOmega) {
  const double omega = 2.0, theory = 2.0 * std::sqrt(2.0) / omega;
  const StabilityLimit& rk4 = limit_of(*study_, Method::kRk4);
  ASSERT_TRUE(rk4.bracketed);
  EXPECT_NEAR(rk4.measured_s / theory, 1.0, 0.05);
  EXPECT_NEAR(rk4.theory_undamped_s, theory, 1e-6 * theory);
  // Below the limit it was stable, above it failed.
  EXPECT_LT(rk4.last_stable_s, rk4.first_failed_s);
  EXPECT_LE(rk4.last_stable_s, theory * 1.01);
}

TEST_F(OscillatorStability, EulerAndMidpointFailWhereTheirGrowthReachesTheFactor) {
  // No stable step undamped: the measured failure step is where |R|^(T/h) reaches the
  // factor, sampled a few times per period (hence the 15%).
  for (Method m : {Method::kEuler, Method::kMidpoint}) {
    const StabilityLimit& l = limit_of(*study_, m);
    ASSERT_TRUE(l.bracketed) << method_name(m);
    EXPECT_EQ(l.theory_damped_s, 0.0);
    EXPECT_GT(l.theory_growth_s, 0.0);
    EXPECT_NEAR(l.measured_s / l.theory_growth_s, 1.0, 0.15) << method_name(m);
  }
}

TEST_F(OscillatorStability, CsvListsEveryRunWithItsStatus) {
  const std::string path = ::testing::TempDir() + "stability_test.csv";
  write_stability_csv(*study_, path);
  std::ifstream in(path);
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header,
            "method,dt_s,h_omega_max,status,criterion,phase,displacement_growth,energy_growth,"
            "sim_time_s,wall_s,force_evals");
  int rows = 0, failed = 0;
  while (std::getline(in, line)) {
    ++rows;
    failed += line.find(",failed,") != std::string::npos ? 1 : 0;
  }
  EXPECT_EQ(rows, static_cast<int>(study_->runs.size()));
  EXPECT_GE(failed, 3);  // at least one per method
  std::remove(path.c_str());
}

// A stiff oscillator (omega = 1000 rad/s, RK4's limit 2.83 ms) at 10 fps: the implicit
// ladder runs from RK4's limit up to 4 frame intervals, h omega = 400.
class StiffImplicitStability : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const Scene s = oscillator(1.0, 1e6);
    const LatticeSpectrum sp = lattice_spectrum(*s.skin, s.initial, AllBodyKinematics{});
    StabilityConfig c;
    c.methods = {Method::kRk4, Method::kBackwardEuler, Method::kBdf2};
    study_ = new StabilityStudy(run_stability_study(s, sp, c));
  }
  static void TearDownTestSuite() { delete study_; }
  static StabilityStudy* study_;
};
StabilityStudy* StiffImplicitStability::study_ = nullptr;

TEST_F(StiffImplicitStability, ImplicitMethodsStayStableFarPastWhereRk4Fails) {
  const double omega = 1000.0;
  const StabilityLimit& rk4 = limit_of(*study_, Method::kRk4);
  ASSERT_TRUE(rk4.bracketed);
  EXPECT_NEAR(rk4.measured_s * omega, 2.0 * std::sqrt(2.0), 0.15);
  EXPECT_DOUBLE_EQ(study_->frame_interval_s, 0.1);
  for (Method m : {Method::kBackwardEuler, Method::kBdf2}) {
    const StabilityLimit& l = limit_of(*study_, m);
    EXPECT_FALSE(l.bracketed) << method_name(m);
    EXPECT_EQ(l.first_failed_s, 0.0) << method_name(m);
    EXPECT_DOUBLE_EQ(l.no_failure_up_to_s, 4.0 * study_->frame_interval_s) << method_name(m);
    EXPECT_TRUE(std::isinf(l.theory_undamped_s)) << method_name(m);
    int runs = 0;
    bool at_frame = false;
    double largest_h_omega = 0.0;
    for (const StabilityRun& r : study_->runs) {
      if (r.method != m) continue;
      ++runs;
      EXPECT_EQ(r.status, "stable") << method_name(m) << " at h omega " << r.h_omega_max;
      // It ran the whole fixed time (a stable run is not cut short).
      EXPECT_GE(r.sim_time_s, study_->duration_s * (1.0 - 1e-9));
      at_frame = at_frame || std::abs(r.dt_s - 0.1) < 1e-12;
      largest_h_omega = std::max(largest_h_omega, r.h_omega_max);
    }
    EXPECT_GE(runs, 8) << method_name(m);  // the ladder 2.8 .. 90 ms, then 1, 2, 4 frames
    EXPECT_TRUE(at_frame) << method_name(m);
    EXPECT_NEAR(largest_h_omega, 400.0, 1e-6);
  }
  // Where the implicit methods were stable, RK4 failed: every RK4 run past h omega = 2.9.
  for (const StabilityRun& r : study_->runs) {
    if (r.method == Method::kRk4 && r.h_omega_max > 2.9) {
      EXPECT_EQ(r.status, "failed") << r.h_omega_max;
    }
  }
}

}  // namespace
}  // namespace jawsim
