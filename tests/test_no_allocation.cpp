// A step allocates nothing: global operator new is counted while stepping.

#include "jawsim/lattice/convex_pieces.hpp"
#include "jawsim/lattice/forces.hpp"
#include "jawsim/lattice/integrator.hpp"
#include "jawsim/lattice/lattice_builders.hpp"
#include "jawsim/lattice/newton_matrix.hpp"

#include <gtest/gtest.h>

#include "allocation_counter.hpp"

namespace jawsim {
namespace {

// A bone box on the mandible just behind the grid's upper rows (z in [-20, -1] mm): the
// jaw's turn about X swings it through the skin, so the contact force and its Jacobian
// are evaluated while stepping.
void add_bone_box(SkinModel& m, const SkinState& s) {
  std::vector<Vec3> corners;
  for (double x : {0.01, 0.04})
    for (double y : {0.02, 0.04})
      for (double z : {-0.02, -0.001}) corners.emplace_back(x, y, z);
  WedgeSlicing one;
  one.pieces = 1;
  one.bands = 1;
  one.directions = 26;
  m.bone_contact =
      make_bone_contact(wedge_pieces(corners, {}, BodyId::kMandible, one), s.x_W, 500.0, 0.02);
}

// The contact is in use at `st`: some node is inside the box.
double contact_depth(const SkinModel& m, const SinusoidalMotion& motion, const SkinState& st) {
  AllBodyKinematics b{};
  motion.kinematics(st.t_s, b);
  return bone_contact_max_depth(m.bone_contact, b, st.x_W.data());
}

TEST(Workspace, SteppingAllocatesNothing) {
  GridLatticeSpec g;
  g.nx = 12;
  g.ny = 9;
  g.anchor_ks = 5.0;
  g.anchor_depth_m = 0.005;
  g.split_y_m = 0.02;
  g.gravity = Vec3(0, -9.81, 0);
  g.node_damping = 0.02;  // so that rest mode converges for every method
  SkinState s;
  SkinModel m = make_grid_lattice(g, &s);
  add_bone_box(m, s);
  ASSERT_FALSE(m.bone_contact.empty());
  SinusoidalMotionSpec spec;
  spec.amplitude_rad = 0.2;
  const SinusoidalMotion motion(spec);
  for (Method method : {Method::kEuler, Method::kMidpoint, Method::kRk4}) {
    for (int mode = 0; mode < 3; ++mode) {  // fixed, adaptive, fixed with sleeping skin
      const bool adaptive = mode == 1;
      IntegratorConfig c;
      c.method = method;
      c.adaptive = adaptive;
      c.activity.enabled = mode == 2;
      c.dt_s = 1e-4;
      c.rtol = 1e-5;
      Integrator integ(m, c);
      SkinState st = s;
      integ.reset(st);
      ASSERT_TRUE(integ.advance_to(st, motion, 0.01).ok());  // warm up
      const long before = jawsim::testing::allocations();
      const AdvanceResult r = integ.advance_to(st, motion, 0.05);
      const double depth = contact_depth(m, motion, st);
      RelaxConfig rc;
      rc.solver = RestSolver::kRelax;
      rc.max_steps = 2000;
      const RelaxResult rr = integ.relax(st, motion, rc);
      const long after = jawsim::testing::allocations();
      ASSERT_TRUE(r.ok());
      ASSERT_TRUE(rr.advance.ok()) << rr.advance.reason;  // a divergence report may allocate
      EXPECT_GT(rr.steps, 0);
      EXPECT_EQ(after - before, 0) << method_name(method) << " mode " << mode;
      EXPECT_GT(depth, 0.0) << "the bone box is in the skin";
      EXPECT_GT(integ.stats().steps_accepted, 10);
    }
  }
}

// The implicit methods and the static Newton solve: assembly, refactorization and
// solves reuse the pattern and buffers sized at the first step.
TEST(Workspace, ImplicitSteppingAndStaticSolveAllocateNothing) {
  GridLatticeSpec g;
  g.nx = 12;
  g.ny = 9;
  g.anchor_ks = 5.0;
  g.anchor_depth_m = 0.005;
  g.split_y_m = 0.02;
  g.kd = 0.001;
  g.gravity = Vec3(0, -9.81, 0);
  g.node_damping = 0.02;
  SkinState s;
  SkinModel m = make_grid_lattice(g, &s);
  add_bone_box(m, s);
  SinusoidalMotionSpec spec;
  spec.amplitude_rad = 0.2;
  const SinusoidalMotion motion(spec);
  for (Method method : {Method::kBackwardEuler, Method::kBdf2}) {
    for (LinearSolverKind solver :
         {LinearSolverKind::kLdlt, LinearSolverKind::kCholmod, LinearSolverKind::kCg}) {
      for (bool adaptive : {false, true}) {
        IntegratorConfig c;
        c.method = method;
        c.adaptive = adaptive;
        c.linear_solver = solver;
        c.dt_s = 2e-3;
        c.rtol = 1e-5;
        c.atol_m = 1e-7;
        Integrator integ(m, c);
        SkinState st = s;
        integ.reset(st);
        ASSERT_TRUE(integ.advance_to(st, motion, 0.02).ok());  // warm up
        RelaxConfig rc;                                        // the static Newton solve
        rc.force_tol_N = 1e-9;
        ASSERT_TRUE(integ.relax(st, motion, rc).advance.ok());
        const long before = jawsim::testing::allocations();
        const long long lib_before = NewtonMatrix::library_allocations();
        const StepStats stats_before = integ.stats();
        const AdvanceResult r = integ.advance_to(st, motion, 0.1);
        const long middle = jawsim::testing::allocations();
        EXPECT_GT(contact_depth(m, motion, st), 0.0)
            << method_name(method) << " " << linear_solver_name(solver) << " adaptive " << adaptive;
        const RelaxResult rr = integ.relax(st, motion, rc);
        const long after = jawsim::testing::allocations();
        const long long lib_after = NewtonMatrix::library_allocations();
        EXPECT_EQ(middle - before, 0) << "stepping";
        // CHOLMOD's own scratch blocks (cholmod_factor.hpp): a fixed few per call, never
        // growing with the run; the other solvers none.
        const long long facts = integ.stats().factorizations - stats_before.factorizations;
        const long long solves = integ.stats().linear_solves - stats_before.linear_solves;
        const long long allowed =
            solver == LinearSolverKind::kCholmod ? 16 * facts + 4 * solves : 0;
        EXPECT_LE(lib_after - lib_before, allowed) << linear_solver_name(solver);
        ASSERT_TRUE(r.ok()) << r.reason;
        ASSERT_TRUE(rr.advance.ok()) << rr.advance.reason;
        EXPECT_GT(rr.steps, 0);
        EXPECT_EQ(after - before, 0)
            << method_name(method) << " " << linear_solver_name(solver) << " adaptive " << adaptive;
        EXPECT_GT(integ.stats().factorizations, 0);
      }
    }
  }
}

}  // namespace
}  // namespace jawsim
