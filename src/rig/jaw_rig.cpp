// The jaw rig in Bullet (double precision). The only translation unit that sees
// Bullet's dynamics; see jaw_rig.hpp for what it promises.

#include "jawsim/rig/jaw_rig.hpp"

#include "so3_hermite.hpp"
#include "tooth_hull_shape.hpp"

#include <BulletCollision/NarrowPhaseCollision/btGjkEpaPenetrationDepthSolver.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkPairDetector.h>
#include <BulletCollision/NarrowPhaseCollision/btPointCollector.h>
#include <BulletCollision/NarrowPhaseCollision/btVoronoiSimplexSolver.h>
#include <BulletSoftBody/btDeformableBodySolver.h>
#include <BulletSoftBody/btDeformableMultiBodyConstraintSolver.h>
#include <BulletSoftBody/btDeformableMultiBodyDynamicsWorld.h>
#include <BulletSoftBody/btSoftBodyRigidBodyCollisionConfiguration.h>
#include <btBulletDynamicsCommon.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace jawsim {

namespace {

static_assert(sizeof(btScalar) == sizeof(double), "jawsim needs Bullet's double-precision build");

/// Bullet's length unit in metres: the rig's world is built in millimetres. Bullet's
/// GJK and EPA carry tolerances tuned for objects about a metre across; on teeth in
/// metres they misjudged distances by up to 27 um and missed a 0.37 mm canine overlap
/// altogether (reporting +0.07 mm), so contacts went missing. Scaled to millimetres
/// the same queries are exact to 1 um. Everything crossing this adapter converts:
/// lengths x kL, masses as is, inertia x kL^2, forces x kL, torques x kL^2, linear
/// velocities x kL, angles and angular velocities as is.
constexpr double kL = 1000.0;

btVector3 to_bt(const Vec3& v) {
  return btVector3(v.x(), v.y(), v.z());
}
Vec3 from_bt(const btVector3& v) {
  return Vec3(v.x(), v.y(), v.z());
}

/// A pose in metres as a Bullet transform (translation in Bullet's mm).
btTransform to_bt(const Iso3& X) {
  const Eigen::Matrix3d& R = X.linear();
  const btMatrix3x3 basis(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1),
                          R(2, 2));
  return btTransform(basis, to_bt(X.translation() * kL));
}

Eigen::Matrix3d from_bt(const btMatrix3x3& B) {
  Eigen::Matrix3d R;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) R(i, j) = B[i][j];
  }
  return R;
}

/// A Bullet transform as a pose in metres.
Iso3 pose_from_bt(const btTransform& X) {
  Iso3 out = Iso3::Identity();
  out.linear() = from_bt(X.getBasis());
  out.translation() = from_bt(X.getOrigin()) / kL;
  return out;
}

/// The principal frame C of a body: origin at the centre of mass, axes along the
/// principal axes of inertia (right-handed). Bullet's rigid bodies live in C.
struct PrincipalFrame {
  Iso3 X_MC = Iso3::Identity();  // body frame M from principal frame C
  Vec3 moments = Vec3::Zero();   // principal moments, kg m^2
};

PrincipalFrame principal_frame(const MassProperties& mp) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(mp.I_Bcm);
  PrincipalFrame f;
  Eigen::Matrix3d R = es.eigenvectors();
  if (R.determinant() < 0.0) R.col(2) = -R.col(2);
  f.X_MC.linear() = R;
  f.X_MC.translation() = mp.p_BCcm;
  f.moments = es.eigenvalues();
  return f;
}

/// One arch: a convex hull per tooth (Bullet units) in a compound, in a body's frame B.
struct Arch {
  std::vector<std::unique_ptr<ToothHullShape>> hulls;
  std::unique_ptr<btCompoundShape> compound = std::make_unique<btCompoundShape>();
};

/// Hull of one tooth, shrunk by the margin so hull + margin is the tooth's surface,
/// added to the arch at its vertex centroid (axes of B).
void add_tooth_hull(const TriangleMesh& tooth, const Iso3& X_BS, double margin_m, Arch& arch) {
  // Vertices in B, in Bullet's unit, relative to their centroid (hull points near
  // their own origin keep GJK's digits).
  std::vector<Vec3> p_B(tooth.vertices.size());
  Vec3 centroid = Vec3::Zero();
  for (std::size_t i = 0; i < p_B.size(); ++i) {
    p_B[i] = X_BS * tooth.vertices[i] * kL;
    centroid += p_B[i];
  }
  centroid /= static_cast<double>(p_B.size());
  for (Vec3& p : p_B) p -= centroid;
  double shrunk = -1.0;
  std::optional<ConvexSupportMap> hull;
  try {
    hull.emplace(shrunk_convex_hull(p_B, margin_m * kL, &shrunk));
  } catch (const std::exception&) {
    throw std::runtime_error("tooth '" + tooth.name + "' has no convex hull with volume");
  }
  // A thin tooth may shrink less than asked: its margin is what it shrank by. The
  // margin is set before the cached AABB, which includes it (with Bullet's default
  // 4 cm margin every tooth pair of the two arches would pass the AABB test, every step).
  auto shape =
      std::make_unique<ToothHullShape>(std::move(*hull), shrunk > 0.0 ? shrunk : margin_m * kL);
  arch.compound->addChildShape(btTransform(btMatrix3x3::getIdentity(), to_bt(centroid)),
                               shape.get());
  arch.hulls.push_back(std::move(shape));
}

Arch build_arch(const std::vector<TriangleMesh>& teeth, const Iso3& X_BS, double margin_m) {
  Arch arch;
  for (const TriangleMesh& tooth : teeth) add_tooth_hull(tooth, X_BS, margin_m, arch);
  return arch;
}

/// Distance between two axis-aligned boxes (0 when they overlap): a lower bound of
/// the distance between anything inside them.
double aabb_distance(const btVector3& min_a, const btVector3& max_a, const btVector3& min_b,
                     const btVector3& max_b) {
  double d2 = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double gap = std::max({0.0, min_b[i] - max_a[i], min_a[i] - max_b[i]});
    d2 += gap * gap;
  }
  return std::sqrt(d2);
}

/// Signed distance between two convex shapes (GJK; EPA depth, negative, on overlap).
/// With a finite `beyond`, GJK may stop as soon as its lower bound shows the shapes
/// farther apart than that (Bullet's maximum distance, on the hulls inside their
/// margins) and then returns its estimate so far, which is above `beyond` too; a pair
/// nearer than `beyond` never meets that exit and gets the converged distance, the
/// same as with no bound (an estimate only falls toward the true distance).
double convex_distance(const btConvexShape& a, const btTransform& X_WA, const btConvexShape& b,
                       const btTransform& X_WB,
                       double beyond = std::numeric_limits<double>::infinity()) {
  btVoronoiSimplexSolver simplex;
  btGjkEpaPenetrationDepthSolver epa;
  btGjkPairDetector gjk(&a, &b, &simplex, &epa);
  btDiscreteCollisionDetectorInterface::ClosestPointInput input;
  input.m_transformA = X_WA;
  input.m_transformB = X_WB;
  const double inner = beyond + a.getMargin() + b.getMargin();
  input.m_maximumDistanceSquared = std::isfinite(inner) ? inner * inner : BT_LARGE_FLOAT;
  btPointCollector result;
  gjk.getClosestPoints(input, result, nullptr);
  return result.m_hasResult ? result.m_distance : std::numeric_limits<double>::infinity();
}

/// Our coordinate of an axis as Bullet's constraint counts it: rotations change sign
/// (R_AB = R_z(-c) R_y(-b) R_x(-a) for Bullet's angles a, b, c; see jaw_joint.hpp),
/// translations are in Bullet's mm.
double to_bullet_coordinate(int axis, double value) {
  return is_rotation_axis(axis) ? -value : value * kL;
}

/// What is recorded after every Bullet step.
struct StepRecord {
  double t_s = 0.0;
  rig::RigidSample body;  // the mandible's principal frame C in W
  JointCoordinates q;     // Bullet's joint coordinates after calculateTransforms()
};

}  // namespace

struct JawRig::Impl {
  JawRigSpec spec;
  JawTrajectory trajectory;
  MassProperties mass;
  PrincipalFrame principal;
  // The frame B that kinematics() reports, fixed in the mandible: M at its initial
  // pose, so X_WB(0) = identity (the BodyMotion convention): X_CB = X_CM X_M0W.
  Iso3 X_CB = Iso3::Identity();
  double h = 1e-3;
  long long n = 0;  // steps taken; Bullet's time is n h

  // Bullet's world; declared before the bodies so it is destroyed after them. The
  // plain rigid world, or (JawBulletSpec::deformable_world) the deformable one that
  // soft bodies can join: same bodies, joint and solver iterations in both.
  std::unique_ptr<btDefaultCollisionConfiguration> collision_config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  btDbvtBroadphase broadphase;
  std::unique_ptr<btDeformableBodySolver> deformable_solver;
  std::unique_ptr<btSequentialImpulseConstraintSolver> solver;
  std::unique_ptr<btDiscreteDynamicsWorld> world_owner;
  btDiscreteDynamicsWorld& world;
  btDeformableMultiBodyDynamicsWorld* deformable_world = nullptr;
  RigWorldMember* member = nullptr;
  Arch upper, lower;
  std::unique_ptr<btRigidBody> skull, mandible;
  std::unique_ptr<btGeneric6DofSpring2Constraint> joint;

  std::vector<StepRecord> ring;  // sized once; step k lives at k % size
  /// teeth_gap_m()'s (upper, lower) tooth pairs with their box distance, mm; reserved
  /// for every pair once, so a query allocates nothing.
  struct GapPair {
    double bound;
    int i, j;
  };
  mutable std::vector<GapPair> gap_pairs;
  Vec3 torque_W = Vec3::Zero(), force_W = Vec3::Zero();
  MandibleLoad* load = nullptr;

  Impl(const JawRigSpec& s, double frame_period_s);
  ~Impl();
  void build_bodies();
  void build_joint();
  void settle(double duration_s);
  void step_once();
  void apply_load();
  void record();
  const StepRecord& at(long long k) const {
    return ring[static_cast<std::size_t>(k % ring.size())];
  }
  long long oldest() const { return std::max(0LL, n - static_cast<long long>(ring.size()) + 1); }
  double time_tolerance() const { return 1e-6 * h; }
};

namespace {

/// Bullet's pools for the rig's world, sized from its teeth. The default configuration
/// pools 4096 persistent manifolds and 4096 collision algorithms (about 9 MB in
/// double precision), and its constructor links every element into a free list, so a
/// fresh process faults in every page of them: about 20 ms of a rig-only run's CPU on
/// this VM for pools the rig never fills. Contact between the arches makes at most one
/// manifold and one child algorithm per (upper, lower) tooth pair, plus the arch
/// pair's compound algorithm; the slack covers the food's soft-rigid algorithms. A pool
/// that ran dry would fall back to the heap (Bullet's default dispatcher flags): the
/// same contacts, only slower. The results do not depend on the pool (tools/
/// rig_speed.py --identical: every bundled jaw scene's jaw.csv, food.csv and
/// bodies.csv byte for byte as with the default pools).
btDefaultCollisionConstructionInfo pool_sizes(const JawGeometry& g) {
  constexpr int kSlack = 64;
  const int pairs = static_cast<int>(g.upper_teeth.size() * g.lower_teeth.size());
  btDefaultCollisionConstructionInfo info;
  info.m_defaultMaxPersistentManifoldPoolSize = pairs + kSlack;
  info.m_defaultMaxCollisionAlgorithmPoolSize = pairs + kSlack;
  return info;
}

/// The world the spec asks for, built into the Impl's owners.
btDiscreteDynamicsWorld& make_world(const JawBulletSpec& b, const JawGeometry& g,
                                    std::unique_ptr<btDefaultCollisionConfiguration>& config,
                                    std::unique_ptr<btCollisionDispatcher>& dispatcher,
                                    btDbvtBroadphase& broadphase,
                                    std::unique_ptr<btDeformableBodySolver>& deformable,
                                    std::unique_ptr<btSequentialImpulseConstraintSolver>& solver,
                                    std::unique_ptr<btDiscreteDynamicsWorld>& world) {
  if (!b.deformable_world) {
    config = std::make_unique<btDefaultCollisionConfiguration>(pool_sizes(g));
    dispatcher = std::make_unique<btCollisionDispatcher>(config.get());
    solver = std::make_unique<btSequentialImpulseConstraintSolver>();
    world = std::make_unique<btDiscreteDynamicsWorld>(dispatcher.get(), &broadphase, solver.get(),
                                                      config.get());
    return *world;
  }
  config = std::make_unique<btSoftBodyRigidBodyCollisionConfiguration>(pool_sizes(g));
  dispatcher = std::make_unique<btCollisionDispatcher>(config.get());
  deformable = std::make_unique<btDeformableBodySolver>();
  auto constraint = std::make_unique<btDeformableMultiBodyConstraintSolver>();
  constraint->setDeformableSolver(deformable.get());
  auto dw = std::make_unique<btDeformableMultiBodyDynamicsWorld>(
      dispatcher.get(), &broadphase, constraint.get(), config.get(), deformable.get());
  // The sparse distance field's cells, in Bullet's unit (mm): 0.2 mm resolves a tooth's
  // cusps; Bullet's default (0.005, meant for metres) would make millions of cells.
  // Its hash table: Bullet's 2383 buckets chain tens of cells each once the food has
  // swept the mouth (every tooth hull keeps its own cells, none is ever collected), and
  // the lookups took a quarter of a chewing run; 65521 buckets keep the chains short.
  dw->getWorldInfo().m_sparsesdf.Initialize(65521);
  dw->getWorldInfo().m_sparsesdf.setDefaultVoxelsz(0.2);
  dw->getWorldInfo().m_sparsesdf.Reset();
  solver = std::move(constraint);
  world = std::move(dw);
  return *world;
}

/// The spec's geometry; throws std::invalid_argument when it has none.
const JawGeometry* require_geometry(const JawRigSpec& s) {
  if (!s.geometry) throw std::invalid_argument("JawRig: the spec has no geometry");
  return s.geometry.get();
}

}  // namespace

JawRig::Impl::Impl(const JawRigSpec& s, double frame_period_s)
    : spec(s),
      trajectory(s.motion),
      world(make_world(s.bullet, *require_geometry(s), collision_config, dispatcher, broadphase,
                       deformable_solver, solver, world_owner)) {
  if (spec.bullet.deformable_world)
    deformable_world = static_cast<btDeformableMultiBodyDynamicsWorld*>(&world);
  if (!(frame_period_s > 0.0)) throw std::invalid_argument("JawRig: frame period must be > 0");
  // The largest step <= dt_s dividing the frame period: frames land on steps.
  const long long per_frame =
      std::max(1LL, static_cast<long long>(std::ceil(frame_period_s / spec.bullet.dt_s - 1e-9)));
  h = frame_period_s / static_cast<double>(per_frame);
  ring.resize(static_cast<std::size_t>(2 * per_frame + 4));

  world.setGravity(to_bt(spec.gravity_W * kL));
  world.getSolverInfo().m_numIterations = spec.bullet.solver_iterations;
  world.getSolverInfo().m_leastSquaresResidualThreshold = spec.bullet.solver_residual;
  build_bodies();
  build_joint();
  gap_pairs.reserve(static_cast<std::size_t>(upper.compound->getNumChildShapes()) *
                    static_cast<std::size_t>(lower.compound->getNumChildShapes()));
  if (spec.settle_s > 0.0) settle(spec.settle_s);
  record();
}

JawRig::Impl::~Impl() {
  world.removeConstraint(joint.get());
  world.removeRigidBody(mandible.get());
  world.removeRigidBody(skull.get());
}

void JawRig::Impl::build_bodies() {
  const JawGeometry& g = *spec.geometry;
  std::vector<const TriangleMesh*> solids;
  for (const auto& m : g.mandible) solids.push_back(&m);
  for (const auto& m : g.lower_teeth) solids.push_back(&m);
  mass = solid_mass_properties(solids, spec.mass_kg);
  if (!(mass.volume_m3 > 0.0)) throw std::runtime_error("JawRig: the mandible encloses no volume");
  principal = principal_frame(mass);
  X_CB = principal.X_MC.inverse() * spec.initial_mandible_pose().inverse();

  // Skull: static, at the identity (world == skull frame); upper teeth in S.
  upper = build_arch(g.upper_teeth, Iso3::Identity(), spec.bullet.margin_m);
  btRigidBody::btRigidBodyConstructionInfo skull_info(0.0, nullptr, upper.compound.get());
  skull = std::make_unique<btRigidBody>(skull_info);
  // Mandible: dynamic, Bullet body frame = principal frame C; lower teeth in C.
  const Iso3 X_CM = principal.X_MC.inverse();
  lower = build_arch(g.lower_teeth, X_CM, spec.bullet.margin_m);
  btRigidBody::btRigidBodyConstructionInfo jaw_info(spec.mass_kg, nullptr, lower.compound.get(),
                                                    to_bt(principal.moments * kL * kL));
  mandible = std::make_unique<btRigidBody>(jaw_info);
  mandible->setCenterOfMassTransform(to_bt(spec.initial_mandible_pose() * principal.X_MC));
  mandible->setActivationState(DISABLE_DEACTIVATION);
  for (btRigidBody* body : {skull.get(), mandible.get()}) {
    body->setFriction(std::sqrt(spec.bullet.friction));  // Bullet multiplies the two
    body->setRestitution(0.0);
    world.addRigidBody(body);
  }
}

void JawRig::Impl::build_joint() {
  const btTransform X_SJ = to_bt(Iso3(Eigen::Translation3d(spec.joint.origin_S)));
  // Jm in C: X_CJ = X_CM X_MJ, and X_MJ = X_SJ because M coincides with S at rest.
  const btTransform X_CJ = to_bt(principal.X_MC.inverse()) * X_SJ;
  joint = std::make_unique<btGeneric6DofSpring2Constraint>(*skull, *mandible, X_SJ, X_CJ, RO_XYZ);
  // Bullet's angles are minus ours (jaw_joint.hpp): [lower, upper] becomes
  // [-upper, -lower], which keeps locked axes locked and free ones free.
  const auto& l = spec.joint.limits;
  joint->setLinearLowerLimit(kL * btVector3(l[0].lower, l[1].lower, l[2].lower));
  joint->setLinearUpperLimit(kL * btVector3(l[0].upper, l[1].upper, l[2].upper));
  joint->setAngularLowerLimit(btVector3(-l[3].upper, -l[4].upper, -l[5].upper));
  joint->setAngularUpperLimit(btVector3(-l[3].lower, -l[4].lower, -l[5].lower));
  const JointCoordinates q0 = trajectory.target(0.0);
  for (int a = 0; a < kJawAxisCount; ++a) {
    const bool rot = is_rotation_axis(a);
    joint->setParam(BT_CONSTRAINT_STOP_ERP, spec.joint.stop_erp, a);
    // CFM is velocity per impulse: 1/kg on a linear row (unit-free in length), and
    // 1/(kg m^2) on an angular row, which Bullet's mm turn into 1/(kg mm^2).
    joint->setParam(BT_CONSTRAINT_STOP_CFM, spec.joint.stop_cfm / (rot ? kL * kL : 1.0), a);
    if (l[a].locked()) continue;  // nothing to drive
    joint->enableMotor(a, true);
    joint->setServo(a, true);
    joint->setParam(BT_CONSTRAINT_ERP, spec.servo.erp, a);  // the servo's gain, see JawServoSpec
    joint->setMaxMotorForce(a,
                            rot ? spec.servo.max_torque_Nm * kL * kL : spec.servo.max_force_N * kL);
    joint->setTargetVelocity(
        a, rot ? spec.servo.rotation_speed_rad_s : spec.servo.translation_speed_m_s * kL);
    joint->setServoTarget(a, to_bullet_coordinate(a, q0.get(a)));
  }
  // false: the joint must not switch off the teeth's collisions.
  world.addConstraint(joint.get(), false);
}

// Steps Bullet with the servos on their t = 0 targets (build_joint set them), without
// counting the steps (the rig's clock is n h), then stops the mandible where it came to
// rest. Zeroing a velocity that is already near zero after a settle several times the
// servos' closing time keeps t = 0 a state of rest exactly, so the recorded velocities
// that the kinematics interpolate start at zero.
void JawRig::Impl::settle(double duration_s) {
  const long long steps = static_cast<long long>(std::ceil(duration_s / h - 1e-9));
  for (long long k = 0; k < steps; ++k) world.stepSimulation(h, 0, h);
  mandible->setLinearVelocity(btVector3(0, 0, 0));
  mandible->setAngularVelocity(btVector3(0, 0, 0));
  mandible->clearForces();
}

void JawRig::Impl::step_once() {
  // The servos aim at the targets for the end of this step.
  const JointCoordinates q = trajectory.target(static_cast<double>(n + 1) * h);
  for (int a = 0; a < kJawAxisCount; ++a) {
    if (!spec.joint.limits[a].locked()) joint->setServoTarget(a, to_bullet_coordinate(a, q.get(a)));
  }
  if (!torque_W.isZero() || !force_W.isZero()) {
    // The force acts at the joint origin fixed in the mandible; Bullet's forces are
    // cleared after every step, so they are applied again before each.
    const btTransform& X_WC = mandible->getCenterOfMassTransform();
    const Vec3 p_CJ = principal.X_MC.inverse() * spec.joint.origin_S;
    mandible->applyTorque(to_bt(torque_W * kL * kL));
    mandible->applyForce(to_bt(force_W * kL), X_WC.getBasis() * to_bt(p_CJ * kL));
  }
  if (load) apply_load();
  if (member) member->before_bullet_step(static_cast<double>(n) * h, h);
  world.stepSimulation(h, 0, h);
  ++n;
  if (member) member->after_bullet_step(static_cast<double>(n) * h, h);
  record();
}

// The load's wrench about Wo moved to the centre of mass: tau_C = M_Wo - p_WC x F.
// Bullet's units: forces x kL, torques x kL^2 (the force's lever arm is in mm too).
void JawRig::Impl::apply_load() {
  const btTransform& X_WC = mandible->getCenterOfMassTransform();
  const Iso3 X_SM = pose_from_bt(X_WC) * principal.X_MC.inverse();
  const MandibleWrench w = load->before_step(static_cast<double>(n) * h, h, X_SM);
  const Vec3 p_WC = from_bt(X_WC.getOrigin()) / kL;
  mandible->applyCentralForce(to_bt(w.force_W * kL));
  mandible->applyTorque(to_bt((w.moment_W - p_WC.cross(w.force_W)) * kL * kL));
}

void JawRig::Impl::record() {
  StepRecord& r = ring[static_cast<std::size_t>(n % ring.size())];
  r.t_s = static_cast<double>(n) * h;
  const btTransform& X_WC = mandible->getCenterOfMassTransform();
  r.body.p_W = from_bt(X_WC.getOrigin()) / kL;
  r.body.R_W = from_bt(X_WC.getBasis());
  r.body.v_W = from_bt(mandible->getLinearVelocity()) / kL;
  r.body.w_W = from_bt(mandible->getAngularVelocity());
  joint->calculateTransforms();         // getAngle() would otherwise be a step old
  r.q.rot_x_rad = -joint->getAngle(0);  // Bullet's angles are minus ours
  r.q.rot_y_rad = -joint->getAngle(1);
  r.q.rot_z_rad = -joint->getAngle(2);
  r.q.trans_x_m = joint->getRelativePivotPosition(0) / kL;
  r.q.trans_y_m = joint->getRelativePivotPosition(1) / kL;
  r.q.trans_z_m = joint->getRelativePivotPosition(2) / kL;
}

JawRig::JawRig(const JawRigSpec& spec, double frame_period_s)
    : impl_(std::make_unique<Impl>(spec, frame_period_s)) {}

JawRig::~JawRig() = default;

void JawRig::prepare(double t_s) {
  while (time_s() < t_s - impl_->time_tolerance()) impl_->step_once();
}

Vec3 JawRig::blend_pivot_S() const {
  return impl_->spec.joint.origin_S;
}

void JawRig::rigid_kinematics(double t_s, AllBodyKinematics& out) const {
  const Impl& m = *impl_;
  const double tol = m.time_tolerance();
  if (t_s < oldest_time_s() - tol || t_s > time_s() + tol) {
    throw std::out_of_range("JawRig::kinematics: t outside the recorded steps");
  }
  rig::RigidSample c;  // the principal frame C at t_s
  if (m.n == 0) {
    c = m.at(0).body;
  } else {
    const long long k =
        std::clamp(static_cast<long long>(std::floor(t_s / m.h)), m.oldest(), m.n - 1);
    const double s = std::clamp((t_s - static_cast<double>(k) * m.h) / m.h, 0.0, 1.0);
    c = rig::hermite_interpolate(m.at(k).body, m.at(k + 1).body, s, m.h);
  }
  out.fill(BodyKinematics{});
  // X_WB = X_WC X_CB; the origin of B moves as a point fixed in C.
  BodyKinematics& jaw = out[static_cast<int>(BodyId::kMandible)];
  jaw.X_WB.linear() = c.R_W * m.X_CB.linear();
  const Vec3 r_W = c.R_W * m.X_CB.translation();
  jaw.X_WB.translation() = c.p_W + r_W;
  jaw.w_WB = c.w_W;
  jaw.v_WBo = c.v_W + c.w_W.cross(r_W);
}

double JawRig::time_s() const {
  return static_cast<double>(impl_->n) * impl_->h;
}
double JawRig::step_s() const {
  return impl_->h;
}
long long JawRig::steps() const {
  return impl_->n;
}
double JawRig::oldest_time_s() const {
  return static_cast<double>(impl_->oldest()) * impl_->h;
}

JointCoordinates JawRig::joint_coordinates() const {
  return impl_->at(impl_->n).q;
}

double JawRig::teeth_gap_m() const {
  const Impl& m = *impl_;
  const btCompoundShape& up = *m.upper.compound;
  const btCompoundShape& lo = *m.lower.compound;
  const btTransform& X_WS = m.skull->getCenterOfMassTransform();
  const btTransform& X_WC = m.mandible->getCenterOfMassTransform();
  // Every pair's box distance first, nearest first: boxes hold the margins too, so
  // boxes apart by d > 0 hold hulls at least d apart, which cannot beat a best below
  // d, and once the nearest pairs have set the best the rest are skipped unseen
  // (overlapping boxes, bound 0, bound nothing and are always measured). The minimum
  // over the pairs measured is the one the pair-by-pair loop found, at a third of the
  // GJK queries late in a chewing cycle (BM_RigTeethGap).
  std::vector<Impl::GapPair>& pairs = m.gap_pairs;
  pairs.clear();
  for (int i = 0; i < up.getNumChildShapes(); ++i) {
    btVector3 min_a, max_a;
    up.getChildShape(i)->getAabb(X_WS * up.getChildTransform(i), min_a, max_a);
    for (int j = 0; j < lo.getNumChildShapes(); ++j) {
      btVector3 min_b, max_b;
      lo.getChildShape(j)->getAabb(X_WC * lo.getChildTransform(j), min_b, max_b);
      pairs.push_back({aabb_distance(min_a, max_a, min_b, max_b), i, j});
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Impl::GapPair& p, const Impl::GapPair& q) {
    return p.bound < q.bound || (p.bound == q.bound && (p.i < q.i || (p.i == q.i && p.j < q.j)));
  });
  double best = std::numeric_limits<double>::infinity();  // Bullet units (mm)
  for (const Impl::GapPair& p : pairs) {
    if (p.bound > 0.0 && p.bound >= best) break;  // sorted: so are all that follow
    best = std::min(best, convex_distance(static_cast<const btConvexShape&>(*up.getChildShape(p.i)),
                                          X_WS * up.getChildTransform(p.i),
                                          static_cast<const btConvexShape&>(*lo.getChildShape(p.j)),
                                          X_WC * lo.getChildTransform(p.j), best));
  }
  return best / kL;
}

JointCoordinates JawRig::target(double t_s) const {
  return impl_->trajectory.target(t_s);
}

Iso3 JawRig::mandible_pose() const {
  return pose_from_bt(impl_->mandible->getCenterOfMassTransform()) *
         impl_->principal.X_MC.inverse();
}

JawFrame JawRig::frame() const {
  return JawFrame{time_s(), joint_coordinates(), teeth_gap_m()};
}

bool JawRig::healthy() const {
  const rig::RigidSample& b = impl_->at(impl_->n).body;
  return b.p_W.allFinite() && b.R_W.allFinite() && b.v_W.allFinite() && b.w_W.allFinite();
}

void JawRig::set_disturbance(const Vec3& torque_W, const Vec3& force_W) {
  impl_->torque_W = torque_W;
  impl_->force_W = force_W;
}

void JawRig::set_load(MandibleLoad* load) {
  impl_->load = load;
}

RigBulletHandles JawRig::bullet_handles() {
  if (!impl_->deformable_world) {
    throw std::logic_error("JawRig: bullet_handles() needs JawBulletSpec::deformable_world");
  }
  RigBulletHandles h;
  h.world = impl_->deformable_world;
  h.solver = impl_->deformable_solver.get();
  h.skull = impl_->skull.get();
  h.mandible = impl_->mandible.get();
  h.length_per_m = kL;
  h.tooth_margin = impl_->spec.bullet.margin_m * kL;
  return h;
}

void JawRig::set_member(RigWorldMember* member) {
  impl_->member = member;
}

const MassProperties& JawRig::mandible_mass() const {
  return impl_->mass;
}
const JawRigSpec& JawRig::spec() const {
  return impl_->spec;
}

}  // namespace jawsim
