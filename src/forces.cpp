#include "jawsim/forces.hpp"

#include <cmath>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace jawsim {

namespace {

// Force on node a of a spring (or anchor) from l = x_a - x_b and w = v_a - v_b:
//   f_a = -ks (|l| - r) l/|l| - kd (w . u) u.
// At |l| = 0 the direction is undefined: a zero-rest spring has the continuous limit
// -ks l = 0 there, and any other spring gets no direction, hence zero force. Both
// branches avoid 0/0, so no NaN can arise from coincident nodes.
inline void spring_force(double lx, double ly, double lz, double wx, double wy, double wz,
                         double rest, double ks, double kd, double& fx, double& fy, double& fz) {
  const double len2 = lx * lx + ly * ly + lz * lz;
  if (len2 > 0.0) {
    const double len = std::sqrt(len2);
    const double inv_len = 1.0 / len;
    const double along = (lx * wx + ly * wy + lz * wz) * inv_len;  // w . u, m/s
    // -(ks (len - r) + kd (w.u)) u, with u = l / len.
    const double c = -(ks * (len - rest) + kd * along) * inv_len;
    fx = c * lx;
    fy = c * ly;
    fz = c * lz;
  } else {
    fx = fy = fz = 0.0;
  }
}

// One spring's force added to f at both of its nodes.
#if defined(__SSE2__)
// The spring loop is bound by loads and stores, not arithmetic: per spring it reads two
// nodes' positions and velocities (12 doubles), the spring (5 words) and updates two
// forces (6 loads, 6 stores), about 23 loads for 2 load ports. With SSE2 a node's (x, y)
// is one 128-bit load and z a 64-bit one, so positions and velocities take 8 loads and
// each force update 2 + 2. The arithmetic is spring_force's, operation for operation in
// the same order (no FMA), so the results are bitwise those of the scalar branch.
inline void add_spring(const Spring& s, const double* x, const double* v, double* f) {
  const double* xa = x + 3 * s.a;
  const double* xb = x + 3 * s.b;
  const double* va = v + 3 * s.a;
  const double* vb = v + 3 * s.b;
  const __m128d l_xy = _mm_sub_pd(_mm_loadu_pd(xa), _mm_loadu_pd(xb));
  const __m128d l_z = _mm_sub_sd(_mm_load_sd(xa + 2), _mm_load_sd(xb + 2));
  const __m128d w_xy = _mm_sub_pd(_mm_loadu_pd(va), _mm_loadu_pd(vb));
  const __m128d w_z = _mm_sub_sd(_mm_load_sd(va + 2), _mm_load_sd(vb + 2));
  const __m128d ll = _mm_mul_pd(l_xy, l_xy);
  const double len2 = _mm_cvtsd_f64(ll) + _mm_cvtsd_f64(_mm_unpackhi_pd(ll, ll)) +
                      _mm_cvtsd_f64(_mm_mul_sd(l_z, l_z));
  double c = 0.0;  // f_a = c l; a zero-length spring gets no force (spring_force)
  if (len2 > 0.0) {
    const double len = std::sqrt(len2);
    const double inv_len = 1.0 / len;
    const __m128d lw = _mm_mul_pd(l_xy, w_xy);
    const double along = (_mm_cvtsd_f64(lw) + _mm_cvtsd_f64(_mm_unpackhi_pd(lw, lw)) +
                          _mm_cvtsd_f64(_mm_mul_sd(l_z, w_z))) *
                         inv_len;
    c = -(s.ks * (len - s.rest_m) + s.kd * along) * inv_len;
  }
  const __m128d cc = _mm_set1_pd(c);
  const __m128d f_xy = _mm_mul_pd(cc, l_xy);
  const __m128d f_z = _mm_mul_sd(cc, l_z);
  double* fa = f + 3 * s.a;
  double* fb = f + 3 * s.b;
  _mm_storeu_pd(fa, _mm_add_pd(_mm_loadu_pd(fa), f_xy));
  _mm_store_sd(fa + 2, _mm_add_sd(_mm_load_sd(fa + 2), f_z));
  _mm_storeu_pd(fb, _mm_sub_pd(_mm_loadu_pd(fb), f_xy));
  _mm_store_sd(fb + 2, _mm_sub_sd(_mm_load_sd(fb + 2), f_z));
}
#else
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
#endif

}  // namespace

void add_spring_forces(const SkinModel& model, const double* x, const double* v, double* f) {
  const Spring* springs = model.springs.data();
  const std::size_t count = model.springs.size();
  for (std::size_t k = 0; k < count; ++k) add_spring(springs[k], x, v, f);
}

void add_anchor_forces(const SkinModel& model, const AllBodyKinematics& bodies, const double* x,
                       const double* v, double* f) {
  for (const Anchor& an : model.anchors) {
    const BodyKinematics& body = bodies[static_cast<int>(an.body)];
    const Vec3 p_WQ = body.point_position(an.p_BQ);
    const Vec3 v_WQ = body.point_velocity(an.p_BQ);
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
      const BodyKinematics& body = bodies[static_cast<int>(an.body)];
      const Vec3 p_WQ = body.point_position(an.p_BQ);
      const Vec3 v_WQ = body.point_velocity(an.p_BQ);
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
  return e;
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
