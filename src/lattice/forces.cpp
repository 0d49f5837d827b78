#include "jawsim/lattice/forces.hpp"

#include <cmath>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace jawsim {

namespace {

// Force on node a of a spring (or anchor) from l = x_a - x_b and w = v_a - v_b:
//   f_a = c l,  c = -(ks (|l| - r) + kd (w . u)) / |l|,  u = l / |l|.
// At |l| = 0 the direction is undefined: a zero-rest spring has the continuous limit
// -ks l = 0 there, and any other spring gets no direction, hence c = 0 and zero force.
// No 0/0 can arise from coincident nodes; a NaN position gives NaN (c = 0 times NaN), so
// a diverged state is never hidden behind finite forces.
//
// The operations are written with n = -1/|l| (exact: IEEE division is sign-symmetric):
// c = (ks (|l| - r) - kd (w . l) n) n is, bit for bit, -(ks (|l| - r) + kd (w . u)) / |l|,
// and it is the form the paired SSE2 kernel below computes lane by lane.
inline void spring_force(double lx, double ly, double lz, double wx, double wy, double wz,
                         double rest, double ks, double kd, double& fx, double& fy, double& fz) {
  const double len2 = lx * lx + ly * ly + lz * lz;
  double c = 0.0;
  if (len2 > 0.0) {
    const double len = std::sqrt(len2);
    const double n = -1.0 / len;
    const double minus_along = (lx * wx + ly * wy + lz * wz) * n;  // -(w . u), m/s
    c = (ks * (len - rest) - kd * minus_along) * n;
  }
  fx = c * lx;
  fy = c * ly;
  fz = c * lz;
}

// One spring's force added to f at both of its nodes (the scalar law above).
inline void add_spring(const Spring& s, const double* x, const double* v, double* f) {
  const double* xa = x + 3 * s.a;
  const double* xb = x + 3 * s.b;
  const double* va = v + 3 * s.a;
  const double* vb = v + 3 * s.b;
  double fx, fy, fz;
  spring_force(xa[0] - xb[0], xa[1] - xb[1], xa[2] - xb[2], va[0] - vb[0], va[1] - vb[1],
               va[2] - vb[2], s.rest_m, s.ks, s.kd, fx, fy, fz);
  double* fa = f + 3 * s.a;
  double* fb = f + 3 * s.b;
  fa[0] += fx;
  fa[1] += fy;
  fa[2] += fz;
  fb[0] -= fx;
  fb[1] -= fy;
  fb[2] -= fz;
}

// One anchor's force added to f at its node (the scalar law).
inline void add_anchor(const Anchor& an, const AllBodyKinematics& bodies, const double* x,
                       const double* v, double* f) {
  Vec3 p_WQ, v_WQ;
  bodies[static_cast<int>(an.body)].point_motion(an.p_BQ, p_WQ, v_WQ);
  const double* xn = x + 3 * an.node;
  const double* vn = v + 3 * an.node;
  double fx, fy, fz;
  spring_force(xn[0] - p_WQ.x(), xn[1] - p_WQ.y(), xn[2] - p_WQ.z(), vn[0] - v_WQ.x(),
               vn[1] - v_WQ.y(), vn[2] - v_WQ.z(), an.rest_m, an.ks, an.kd, fx, fy, fz);
  double* fn = f + 3 * an.node;
  fn[0] += fx;
  fn[1] += fy;
  fn[2] += fz;
}

#if defined(__SSE2__)
// Two springs at a time. Per spring the loop reads two nodes' positions and velocities and
// the spring, updates two forces, and needs one square root and one division; those two
// share one divider unit that is not fully pipelined. On a Xeon of this machine kind the
// same loop with the square root and division taken out ran 1.6x faster, so the divider,
// not memory, set the pace. Pairing puts both springs' square roots in one sqrtpd and both
// divisions in one divpd (a 128-bit op costs about what a scalar one does), and forms the
// sums of squares lane-wise rather than by extracting scalars. Each lane does
// spring_force's operations in the same order, without FMA, so the forces are bitwise
// those of the scalar law.
struct PairDiff {
  __m128d xy0, xy1;  // (x, y) of spring 0's and of spring 1's difference a - b
  __m128d z;         // (z of spring 0, z of spring 1)
};

inline PairDiff pair_difference(const double* a0, const double* b0, const double* a1,
                                const double* b1) {
  PairDiff d;
  d.xy0 = _mm_sub_pd(_mm_loadu_pd(a0), _mm_loadu_pd(b0));
  d.xy1 = _mm_sub_pd(_mm_loadu_pd(a1), _mm_loadu_pd(b1));
  d.z = _mm_sub_pd(_mm_loadh_pd(_mm_load_sd(a0 + 2), a1 + 2),
                   _mm_loadh_pd(_mm_load_sd(b0 + 2), b1 + 2));
  return d;
}

// (p0 . q0, p1 . q1), summed (x + y) + z as spring_force sums.
inline __m128d pair_dot(const PairDiff& p, const PairDiff& q) {
  const __m128d m0 = _mm_mul_pd(p.xy0, q.xy0);
  const __m128d m1 = _mm_mul_pd(p.xy1, q.xy1);
  return _mm_add_pd(_mm_add_pd(_mm_unpacklo_pd(m0, m1), _mm_unpackhi_pd(m0, m1)),
                    _mm_mul_pd(p.z, q.z));
}

// f_node += (f_xy, low lane of f_z), and its opposite.
inline void add_to_node(double* f_node, __m128d f_xy, __m128d f_z) {
  _mm_storeu_pd(f_node, _mm_add_pd(_mm_loadu_pd(f_node), f_xy));
  _mm_store_sd(f_node + 2, _mm_add_sd(_mm_load_sd(f_node + 2), f_z));
}
inline void subtract_from_node(double* f_node, __m128d f_xy, __m128d f_z) {
  _mm_storeu_pd(f_node, _mm_sub_pd(_mm_loadu_pd(f_node), f_xy));
  _mm_store_sd(f_node + 2, _mm_sub_sd(_mm_load_sd(f_node + 2), f_z));
}

// The pair's coefficients c (f_a = c l, one lane a spring), lane for lane the c of
// spring_force. A lane with len2 > 0 (false for 0 and for NaN) gets spring_force's c; any
// other lane gets c = 0, as the scalar branch does. Masked lanes divide by 1, never by 0.
inline __m128d pair_coefficient(const PairDiff& l, const PairDiff& w, __m128d rest, __m128d ks,
                                __m128d kd) {
  const __m128d len2 = pair_dot(l, l);
  const __m128d lw = pair_dot(l, w);
  const __m128d one = _mm_set1_pd(1.0);
  const __m128d live = _mm_cmpgt_pd(len2, _mm_setzero_pd());
  const __m128d len = _mm_sqrt_pd(len2);
  const __m128d n =
      _mm_div_pd(_mm_set1_pd(-1.0), _mm_or_pd(_mm_and_pd(live, len), _mm_andnot_pd(live, one)));
  const __m128d minus_along = _mm_mul_pd(lw, n);  // -(w . u), m/s
  const __m128d tension =
      _mm_sub_pd(_mm_mul_pd(ks, _mm_sub_pd(len, rest)), _mm_mul_pd(kd, minus_along));
  return _mm_and_pd(live, _mm_mul_pd(tension, n));
}

// The pair's forces on their first nodes: (x, y) of each, and (z0, z1).
struct PairForce {
  __m128d xy0, xy1, z;
};
inline PairForce pair_force(const PairDiff& l, __m128d c) {
  return {_mm_mul_pd(_mm_unpacklo_pd(c, c), l.xy0), _mm_mul_pd(_mm_unpackhi_pd(c, c), l.xy1),
          _mm_mul_pd(c, l.z)};
}

inline void add_spring_pair(const Spring& s0, const Spring& s1, const double* x, const double* v,
                            double* f) {
  const PairDiff l = pair_difference(x + 3 * s0.a, x + 3 * s0.b, x + 3 * s1.a, x + 3 * s1.b);
  const PairDiff w = pair_difference(v + 3 * s0.a, v + 3 * s0.b, v + 3 * s1.a, v + 3 * s1.b);
  const __m128d c = pair_coefficient(l, w, _mm_set_pd(s1.rest_m, s0.rest_m),
                                     _mm_set_pd(s1.ks, s0.ks), _mm_set_pd(s1.kd, s0.kd));
  const PairForce fa = pair_force(l, c);
  const __m128d fz1 = _mm_unpackhi_pd(fa.z, fa.z);
  // Springs k and k + 1 may share a node: the four updates run in spring order.
  add_to_node(f + 3 * s0.a, fa.xy0, fa.z);
  subtract_from_node(f + 3 * s0.b, fa.xy0, fa.z);
  add_to_node(f + 3 * s1.a, fa.xy1, fz1);
  subtract_from_node(f + 3 * s1.b, fa.xy1, fz1);
}

// Two anchors: their points Q in W (position and velocity, by BodyKinematics as the scalar
// path computes them) and then the same paired law as for springs, with b = Q.
inline void add_anchor_pair(const Anchor& a0, const Anchor& a1, const AllBodyKinematics& bodies,
                            const double* x, const double* v, double* f) {
  const BodyKinematics& body0 = bodies[static_cast<int>(a0.body)];
  const BodyKinematics& body1 = bodies[static_cast<int>(a1.body)];
  Vec3 p_WQ0, v_WQ0, p_WQ1, v_WQ1;
  PairDiff l, w;
  if (a0.kd == 0.0 && a1.kd == 0.0) {
    // Undamped anchors (the faces' default, anchor_kd 0): the force needs no velocity,
    // and w = 0 gives pair_coefficient exactly the terms kd = 0 leaves (0 * (w . u)).
    const Vec3 r_WQ0 = body0.X_WB.linear() * a0.p_BQ;  // as point_motion forms them
    const Vec3 r_WQ1 = body1.X_WB.linear() * a1.p_BQ;
    p_WQ0 = r_WQ0 + body0.X_WB.translation();
    p_WQ1 = r_WQ1 + body1.X_WB.translation();
    l = pair_difference(x + 3 * a0.node, p_WQ0.data(), x + 3 * a1.node, p_WQ1.data());
    w = PairDiff{_mm_setzero_pd(), _mm_setzero_pd(), _mm_setzero_pd()};
  } else {
    body0.point_motion(a0.p_BQ, p_WQ0, v_WQ0);
    body1.point_motion(a1.p_BQ, p_WQ1, v_WQ1);
    l = pair_difference(x + 3 * a0.node, p_WQ0.data(), x + 3 * a1.node, p_WQ1.data());
    w = pair_difference(v + 3 * a0.node, v_WQ0.data(), v + 3 * a1.node, v_WQ1.data());
  }
  const __m128d c = pair_coefficient(l, w, _mm_set_pd(a1.rest_m, a0.rest_m),
                                     _mm_set_pd(a1.ks, a0.ks), _mm_set_pd(a1.kd, a0.kd));
  const PairForce fa = pair_force(l, c);
  // A node has several anchors, often next to each other: updates in anchor order.
  add_to_node(f + 3 * a0.node, fa.xy0, fa.z);
  add_to_node(f + 3 * a1.node, fa.xy1, _mm_unpackhi_pd(fa.z, fa.z));
}
#endif

}  // namespace

void add_spring_forces(const SkinModel& model, const double* x, const double* v, double* f) {
  const Spring* springs = model.springs.data();
  const std::size_t count = model.springs.size();
  std::size_t k = 0;
#if defined(__SSE2__)
  for (; k + 1 < count; k += 2) add_spring_pair(springs[k], springs[k + 1], x, v, f);
#endif
  for (; k < count; ++k) add_spring(springs[k], x, v, f);
}

void add_anchor_forces(const SkinModel& model, const AllBodyKinematics& bodies, const double* x,
                       const double* v, double* f) {
  const Anchor* anchors = model.anchors.data();
  const std::size_t count = model.anchors.size();
  std::size_t k = 0;
#if defined(__SSE2__)
  for (; k + 1 < count; k += 2) add_anchor_pair(anchors[k], anchors[k + 1], bodies, x, v, f);
#endif
  for (; k < count; ++k) add_anchor(anchors[k], bodies, x, v, f);
}

void compute_net_forces(const SkinModel& model, const AllBodyKinematics& bodies, const double* x,
                        const double* v, double* f) {
  const int n = model.node_count();
  const double c = model.node_damping;
  const Vec3& g = model.gravity;
  for (int i = 0; i < n; ++i) {
    const double m = model.mass_kg[i];
    for (int d = 0; d < 3; ++d) f[3 * i + d] = m * g[d] - c * v[3 * i + d];
  }
  add_spring_forces(model, x, v, f);
  add_anchor_forces(model, bodies, x, v, f);
  add_bone_contact_forces(model.bone_contact, bodies, x, f);
}

void compute_node_forces(const SkinModel& model, const NodeIncidence& inc,
                         const AllBodyKinematics& bodies, const int* nodes, std::size_t count,
                         const double* x, const double* v, double* f) {
  const double c = model.node_damping;
  const Vec3& g = model.gravity;
  for (std::size_t q = 0; q < count; ++q) {
    const int i = nodes[q];
    const double* xi = x + 3 * i;
    const double* vi = v + 3 * i;
    const double m = model.mass_kg[i];
    double fx = m * g.x() - c * vi[0], fy = m * g.y() - c * vi[1], fz = m * g.z() - c * vi[2];
    for (int e = inc.spring_start[i]; e < inc.spring_start[i + 1]; ++e) {
      const Spring& s = model.springs[inc.spring_index[e]];
      const int j = inc.spring_other[e];
      const double* xj = x + 3 * j;
      const double* vj = v + 3 * j;
      double sx, sy, sz;  // the law is symmetric: seen from i, l = x_i - x_j
      spring_force(xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2], vi[0] - vj[0], vi[1] - vj[1],
                   vi[2] - vj[2], s.rest_m, s.ks, s.kd, sx, sy, sz);
      fx += sx;
      fy += sy;
      fz += sz;
    }
    for (int e = inc.anchor_start[i]; e < inc.anchor_start[i + 1]; ++e) {
      const Anchor& an = model.anchors[inc.anchor_index[e]];
      Vec3 p_WQ, v_WQ;
      bodies[static_cast<int>(an.body)].point_motion(an.p_BQ, p_WQ, v_WQ);
      double sx, sy, sz;
      spring_force(xi[0] - p_WQ.x(), xi[1] - p_WQ.y(), xi[2] - p_WQ.z(), vi[0] - v_WQ.x(),
                   vi[1] - v_WQ.y(), vi[2] - v_WQ.z(), an.rest_m, an.ks, an.kd, sx, sy, sz);
      fx += sx;
      fy += sy;
      fz += sz;
    }
    f[3 * i] = fx;
    f[3 * i + 1] = fy;
    f[3 * i + 2] = fz;
    add_bone_contact_force(model.bone_contact, bodies, i, x, f);
  }
}

namespace {
double spring_energy(const Vec3& l, double rest, double ks) {
  const double stretch = l.norm() - rest;
  return 0.5 * ks * stretch * stretch;
}
}  // namespace

double potential_energy(const SkinModel& model, const AllBodyKinematics& bodies, const double* x) {
  auto node = [x](int i) { return Eigen::Map<const Vec3>(x + 3 * i); };
  double e = 0.0;
  for (const Spring& s : model.springs) e += spring_energy(node(s.a) - node(s.b), s.rest_m, s.ks);
  for (const Anchor& a : model.anchors) {
    const Vec3 p_WQ = bodies[static_cast<int>(a.body)].point_position(a.p_BQ);
    e += spring_energy(node(a.node) - p_WQ, a.rest_m, a.ks);
  }
  for (int i = 0; i < model.node_count(); ++i) e -= model.mass_kg[i] * model.gravity.dot(node(i));
  return e + bone_contact_energy(model.bone_contact, bodies, x);
}

double kinetic_energy(const SkinModel& model, const double* v) {
  double e = 0.0;
  for (int i = 0; i < model.node_count(); ++i) {
    const Eigen::Map<const Vec3> vi(v + 3 * i);
    e += 0.5 * model.mass_kg[i] * vi.squaredNorm();
  }
  return e;
}

}  // namespace jawsim
