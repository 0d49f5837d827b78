#include "jawsim/face/face_skin.hpp"

#include "jawsim/lattice/blend_frames.hpp"

#include <Eigen/SparseCholesky>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <queue>

namespace jawsim {

namespace {

using Adjacency = std::vector<std::vector<std::pair<int, double>>>;  // (neighbour, length)

Adjacency build_adjacency(const SurfaceMesh& mesh, const std::vector<std::pair<int, int>>& edges) {
  Adjacency adj(mesh.vertices_W.size());
  for (const auto& [a, b] : edges) {
    const double len = (mesh.vertices_W[a] - mesh.vertices_W[b]).norm();
    adj[a].emplace_back(b, len);
    adj[b].emplace_back(a, len);
  }
  return adj;
}

// Dijkstra along mesh edges from seed vertices at given start distances.
std::vector<double> surface_distances(const Adjacency& adj,
                                      const std::vector<std::pair<int, double>>& seeds) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> d(adj.size(), inf);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  for (const auto& [v, start] : seeds) {
    if (start < d[v]) {
      d[v] = start;
      queue.emplace(start, v);
    }
  }
  while (!queue.empty()) {
    const auto [dv, v] = queue.top();
    queue.pop();
    if (dv > d[v]) continue;
    for (const auto& [w, len] : adj[v]) {
      if (dv + len < d[w]) {
        d[w] = dv + len;
        queue.emplace(d[w], w);
      }
    }
  }
  return d;
}

// Seeds at both ends of every edge that passes the test, each at half the edge's length
// (the line or point runs through the middle of the edge).
template <class Pred>
std::vector<std::pair<int, double>> mid_edge_seeds(const SurfaceMesh& mesh,
                                                   const std::vector<std::pair<int, int>>& edges,
                                                   Pred&& take) {
  std::vector<std::pair<int, double>> seeds;
  for (const auto& [a, b] : edges) {
    if (!take(a, b)) continue;
    const double half = 0.5 * (mesh.vertices_W[a] - mesh.vertices_W[b]).norm();
    seeds.emplace_back(a, half);
    seeds.emplace_back(b, half);
  }
  return seeds;
}

// Distance along mesh edges to the parting line (the middle of every cross-region edge).
// Infinite when the mesh has no parting line (one region only).
std::vector<double> parting_distances(const SurfaceMesh& mesh,
                                      const std::vector<std::pair<int, int>>& edges,
                                      const Adjacency& adj) {
  return surface_distances(adj, mid_edge_seeds(mesh, edges, [&](int a, int b) {
                             return mesh.region[a] != mesh.region[b];
                           }));
}

// Boundary neighbours of every vertex (the ends of the edges used by one triangle only).
std::vector<std::vector<int>> boundary_neighbours(const SurfaceMesh& mesh) {
  std::map<std::pair<int, int>, int> uses;
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) ++uses[std::minmax(t[k], t[(k + 1) % 3])];
  std::vector<std::vector<int>> nb(mesh.vertices_W.size());
  for (const auto& [e, n] : uses) {
    if (n != 1) continue;
    nb[e.first].push_back(e.second);
    nb[e.second].push_back(e.first);
  }
  return nb;
}

// The mouth corners. A corner is a boundary vertex where the mouth's boundary loop turns
// from one lip to the other: its two boundary neighbours are in different regions and
// leave it in nearly the same direction (the lips' rows, 0.2 mm apart, at an angle well
// under 60 deg), unlike a point where a parting line meets an outer rim (neighbours on
// opposite sides).
std::vector<int> mouth_corners(const SurfaceMesh& mesh,
                               const std::vector<std::vector<int>>& boundary) {
  constexpr double kCosCorner = 0.5;  // 60 deg
  std::vector<int> corners;
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    const auto& nb = boundary[v];
    if (nb.size() != 2 || mesh.region[nb[0]] == mesh.region[nb[1]]) continue;
    const Vec3 a = (mesh.vertices_W[nb[0]] - mesh.vertices_W[v]).normalized();
    const Vec3 b = (mesh.vertices_W[nb[1]] - mesh.vertices_W[v]).normalized();
    if (a.dot(b) > kCosCorner) corners.push_back(v);
  }
  return corners;
}

// Distance along mesh edges to the nearest mouth corner; infinite without a mouth.
std::vector<double> corner_distances(const Adjacency& adj, const std::vector<int>& corners) {
  std::vector<std::pair<int, double>> seeds;
  for (int v : corners) seeds.emplace_back(v, 0.0);
  return surface_distances(adj, seeds);
}

// The mouth slit: the boundary loop(s) through the corners (both lips' free edges),
// found by walking boundary edges from each corner. A hole without a corner (an eye's
// fissure) or the outer rim is not part of it.
std::vector<char> slit_vertices(const std::vector<std::vector<int>>& boundary,
                                const std::vector<int>& corners) {
  std::vector<char> on(boundary.size(), 0);
  std::vector<int> stack(corners.begin(), corners.end());
  for (int v : corners) on[v] = 1;
  while (!stack.empty()) {
    const int v = stack.back();
    stack.pop_back();
    for (int w : boundary[v]) {
      if (on[w]) continue;
      on[w] = 1;
      stack.push_back(w);
    }
  }
  return on;
}

// Lumped masses: a third of each incident triangle's area times thickness and density.
std::vector<double> lumped_masses(const SurfaceMesh& mesh, const FaceSkinParams& p) {
  std::vector<double> m(mesh.vertices_W.size(), 0.0);
  for (const auto& t : mesh.triangles) {
    const Vec3& a = mesh.vertices_W[t[0]];
    const double area = 0.5 * (mesh.vertices_W[t[1]] - a).cross(mesh.vertices_W[t[2]] - a).norm();
    for (int k = 0; k < 3; ++k) m[t[k]] += p.density_kg_m3 * p.thickness_m * area / 3.0;
  }
  // An isolated vertex still needs a finite mass: give it the smallest nonzero one.
  double smallest = std::numeric_limits<double>::infinity();
  for (double mi : m) {
    if (mi > 0.0) smallest = std::min(smallest, mi);
  }
  for (double& mi : m) {
    if (!(mi > 0.0)) mi = std::isfinite(smallest) ? smallest : 1e-6;
  }
  return m;
}

void add_spring(FaceSkin& skin, int a, int b, double ks, double kd) {
  const double rest = (skin.initial.x(a) - skin.initial.x(b)).norm();
  skin.model.springs.push_back(Spring{a, b, rest, ks, kd});
}

// Flap springs: for each interior edge, the two vertices opposite it.
int add_flap_springs(const SurfaceMesh& mesh, const FaceSkinParams& p, FaceSkin& skin) {
  std::map<std::pair<int, int>, std::vector<int>> opposite;
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3], c = t[(k + 2) % 3];
      opposite[{std::min(a, b), std::max(a, b)}].push_back(c);
    }
  }
  int count = 0;
  for (const auto& [edge, opp] : opposite) {
    if (opp.size() != 2 || opp[0] == opp[1]) continue;
    add_spring(skin, opp[0], opp[1], p.bend_ks, p.bend_kd);
    ++count;
  }
  return count;
}

// Ties outer node i to inner point j, carried by the blend frame of j's weight w
// (blend_frames.hpp). Frames exist at w_k = k / K; with u = w K = k + f the anchor is
// split between frames k and k + 1 with stiffness (1 - f) ks and f ks, so the point
// follows the jaw's arc up to the sagitta of one interval. K = 1 would be the plain
// skull/mandible split, whose chord cuts inside the opened jaw.
// scale: the node's area factor (anchor_area_scale).
void add_anchor_pair(FaceSkin& skin, int i, int j, const FaceSkinParams& p, double scale) {
  // kChord: the two end frames only (skull and mandible), the chord of the whole motion.
  const int steps = p.blend_path == BlendPath::kArc ? kBlendSteps : 1;
  const double w_min = p.blend_path == BlendPath::kArc ? kLowestMandibleWeight : 0.0;
  const double u = std::clamp(skin.mandible_weight[j], w_min, 1.0) * steps;
  const int k = std::min(static_cast<int>(std::floor(u)), steps - 1);
  const double f = u - k;
  const int stride = kBlendSteps / steps;  // blend level of frame k
  const double rest = (skin.initial.x(i) - skin.inner_W[j]).norm();
  // tau of the stiffness on the translating frames T (level 0 is the skull), the rest
  // on the turning ones.
  const double tau = skin.translate_share.empty() ? 0.0 : skin.translate_share[j];
  // sigma of the translating share on the neck frames N.
  const double sigma = skin.neck_share.empty() ? 0.0 : skin.neck_share[j];
  constexpr double kNegligible = 1e-9;
  auto add = [&](BodyId body, double share) {
    if (share <= kNegligible) return;
    skin.model.anchors.push_back(Anchor{i, body, skin.inner_W[j], rest, share * scale * p.anchor_ks,
                                        share * scale * p.anchor_kd});
  };
  // The translating and neck frames have no level below 0: a negative weight's share on
  // them stays on the skull (no skin under the mandible has one).
  const auto translating = [](int level) {
    return level <= 0 ? BodyId::kSkull : translate_body(level);
  };
  const auto neck = [](int level) { return level <= 0 ? BodyId::kSkull : neck_body(level); };
  const double t_share = tau * (1.0 - sigma), n_share = tau * sigma;
  add(blend_body(k * stride), (1.0 - tau) * (1.0 - f));
  add(blend_body((k + 1) * stride), (1.0 - tau) * f);
  add(translating(k * stride), t_share * (1.0 - f));
  add(translating((k + 1) * stride), t_share * f);
  add(neck(k * stride), n_share * (1.0 - f));
  add(neck((k + 1) * stride), n_share * f);
}

// Lip seal: each upper-lip boundary vertex joined to the nearest lower-lip boundary
// vertex within max gap that it does not already share an edge with.
int add_lip_seal(const SurfaceMesh& mesh, const std::vector<std::pair<int, int>>& edges,
                 const FaceSkinParams& p, FaceSkin& skin) {
  if (p.lip_seal_ks <= 0.0) return 0;
  std::map<std::pair<int, int>, int> uses;
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      ++uses[{std::min(a, b), std::max(a, b)}];
    }
  }
  std::vector<int> upper, lower;
  std::vector<bool> on_boundary(mesh.vertices_W.size(), false);
  for (const auto& [e, n] : uses) {
    if (n == 1) on_boundary[e.first] = on_boundary[e.second] = true;
  }
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    if (!on_boundary[v]) continue;
    (mesh.region[v] == FaceRegion::kUpper ? upper : lower).push_back(v);
  }
  int count = 0;
  for (int u : upper) {
    int best = -1;
    double best_d = p.lip_seal_max_gap_m;
    for (int l : lower) {
      const double d = (mesh.vertices_W[u] - mesh.vertices_W[l]).norm();
      if (d <= best_d && !std::binary_search(edges.begin(), edges.end(),
                                             std::make_pair(std::min(u, l), std::max(u, l)))) {
        best = l;
        best_d = d;
      }
    }
    if (best < 0) continue;
    // Rest length: the lips' distance at rest (they touch but are separate rows), so
    // the seal pulls only once the jaw parts them.
    skin.model.springs.push_back(Spring{u, best, best_d, p.lip_seal_ks, 0.0});
    skin.lip_pairs.emplace_back(u, best);
    ++count;
  }
  return count;
}

// The harmonic mandible weight (BlendField::kHarmonic): pinned values where given
// (pinned[i] not NaN: a pin may be negative, the lift frame's), elsewhere the solution of L w = 0
// with L the graph Laplacian of the mesh edges weighted by 1 / length. Reduced to the free nodes:
// L_ff w_f = -L_fp w_p, symmetric positive definite when every connected part has a pinned node (a
// part without one keeps its band weight).
std::vector<double> harmonic_weights(const Adjacency& adj, const std::vector<double>& pinned,
                                     const std::vector<double>& fallback) {
  const int n = static_cast<int>(adj.size());
  std::vector<int> index(n, -1);
  int free = 0;
  for (int i = 0; i < n; ++i)
    if (std::isnan(pinned[i])) index[i] = free++;
  std::vector<double> w(n);
  for (int i = 0; i < n; ++i) w[i] = std::isnan(pinned[i]) ? fallback[i] : pinned[i];
  if (free == 0) return w;
  std::vector<Eigen::Triplet<double>> entries;
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(free);
  for (int i = 0; i < n; ++i) {
    if (index[i] < 0) continue;
    double diag = 0.0;
    for (const auto& [j, len] : adj[i]) {
      const double k = 1.0 / std::max(len, 1e-9);
      diag += k;
      if (index[j] >= 0) {
        entries.emplace_back(index[i], index[j], -k);
      } else {
        rhs[index[i]] += k * pinned[j];
      }
    }
    entries.emplace_back(index[i], index[i], diag + 1e-12);  // isolated: keeps it regular
  }
  Eigen::SparseMatrix<double> L(free, free);
  L.setFromTriplets(entries.begin(), entries.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(L);
  if (solver.info() != Eigen::Success) return w;
  const Eigen::VectorXd x = solver.solve(rhs);
  for (int i = 0; i < n; ++i)
    if (index[i] >= 0) w[i] = std::clamp(x[index[i]], kLowestMandibleWeight, 1.0);
  return w;
}

// The pins of the harmonic field (FaceSkinParams::blend_field) and its solution: the
// mouth slit's nodes on the lips' ramp from the corner, upper-face nodes farther than
// harmonic_upper_m from the parting line at 0, lower-face nodes farther than
// harmonic_lower_m at harmonic_lower_w.
std::vector<double> harmonic_field(const SurfaceMesh& mesh, const Adjacency& adj,
                                   const std::vector<char>& slit, const FaceSkin& skin,
                                   const FaceSkinParams& p) {
  const int n = mesh.vertex_count();
  const double w_corner = p.lip_weights.y();
  std::vector<double> pinned(n, std::numeric_limits<double>::quiet_NaN());
  for (int i = 0; i < n; ++i) {
    const bool lower = mesh.region[i] == FaceRegion::kLower;
    const double d = skin.parting_distance_m[i];
    if (slit[i]) {
      const double w_lip = lower ? p.lip_weights.z() : p.lip_weights.x();
      const double t = p.corner_radius_m > 0.0
                           ? std::min(1.0, skin.corner_distance_m[i] / p.corner_radius_m)
                           : (skin.corner_distance_m[i] > 0.0 ? 1.0 : 0.0);
      pinned[i] = w_corner + (w_lip - w_corner) * t;
    } else if (!lower && d > p.harmonic_upper_m) {
      pinned[i] = 0.0;
    } else if (lower && d > p.harmonic_lower_m) {
      pinned[i] = p.harmonic_lower_w;
    }
  }
  return harmonic_weights(adj, pinned, skin.mandible_weight);
}

// The modiolus' stiffening of an edge spring whose ends are on average at corner
// distance d (FaceSkinParams::modiolus_radius_m): linear from modiolus_edge_scale at the
// corner to 1 at the radius.
double modiolus_scale(double d, const FaceSkinParams& p) {
  if (!(p.modiolus_radius_m > 0.0) || !(d < p.modiolus_radius_m)) return 1.0;
  return 1.0 + (p.modiolus_edge_scale - 1.0) * (1.0 - d / p.modiolus_radius_m);
}

// A smoothstep in the rest height y, per vertex: 0 above top_m, 1 below bottom_m, 3 s^2 -
// 2 s^3 between (s the fraction of the way down), so the share it gives grows without a
// kink at either end.
std::vector<double> height_smoothstep(const SurfaceMesh& mesh, double top_m, double bottom_m) {
  std::vector<double> share(mesh.vertices_W.size());
  const double span = top_m - bottom_m;
  for (std::size_t i = 0; i < share.size(); ++i) {
    const double s = std::clamp((top_m - mesh.vertices_W[i].y()) / span, 0.0, 1.0);
    share[i] = s * s * (3.0 - 2.0 * s);
  }
  return share;
}

// The share tau of each inner point's anchors on the translating frames
// (FaceSkinParams::submental_frames): 0 above translate_top_m, 1 below
// translate_bottom_m. Empty when the frames all turn.
std::vector<double> translate_shares(const SurfaceMesh& mesh, const FaceSkinParams& p) {
  if (p.submental_frames != SubmentalFrames::kTranslate) return {};
  return height_smoothstep(mesh, p.translate_top_m, p.translate_bottom_m);
}

// The share sigma of each inner point's translating anchors on the neck frames
// (FaceSkinParams::neck_scale): 0 above neck_top_m, 1 below neck_bottom_m. Empty when
// the frames all turn or the neck frames are off.
std::vector<double> neck_shares(const SurfaceMesh& mesh, const FaceSkinParams& p) {
  if (p.submental_frames != SubmentalFrames::kTranslate || p.neck_scale == Vec3::Ones()) return {};
  return height_smoothstep(mesh, p.neck_top_m, p.neck_bottom_m);
}

// The anchor stiffness factor of a node of mass m (FaceSkinParams::anchor_area_m2):
// max(1, A / A_ref) with its lumped area A = m / (rho t).
double anchor_area_scale(double mass_kg, const FaceSkinParams& p) {
  if (!(p.anchor_area_m2 > 0.0)) return 1.0;
  const double area_m2 = mass_kg / (p.density_kg_m3 * p.thickness_m);
  return std::max(1.0, area_m2 / p.anchor_area_m2);
}

}  // namespace

double mandible_blend(double s, double width_m) {
  const double u = std::clamp(0.5 + 0.5 * s / width_m, 0.0, 1.0);
  return u * u * (3.0 - 2.0 * u);
}

double corner_blend(double w, double corner_distance_m, double radius_m) {
  if (!(radius_m > 0.0) || !(corner_distance_m < radius_m)) return w;
  return 0.5 + (w - 0.5) * (corner_distance_m / radius_m);
}

FaceSkin build_face_skin(const SurfaceMesh& mesh, const FaceSkinParams& p) {
  FaceSkin skin;
  const int n = mesh.vertex_count();
  skin.triangles = mesh.triangles;
  skin.blend_path = p.blend_path;
  skin.initial.x_W.resize(3 * n);
  skin.initial.v_W = Eigen::VectorXd::Zero(3 * n);
  for (int i = 0; i < n; ++i) skin.initial.x(i) = mesh.vertices_W[i];

  const auto edges = mesh_edges(mesh);
  const Adjacency adj = build_adjacency(mesh, edges);
  const std::vector<Vec3> normals = vertex_normals(mesh);
  skin.parting_distance_m = parting_distances(mesh, edges, adj);
  skin.mandible_weight.resize(n);
  skin.inner_W.resize(n);
  const std::vector<std::vector<int>> boundary = boundary_neighbours(mesh);
  const std::vector<int> corners = mouth_corners(mesh, boundary);
  skin.corner_distance_m = corner_distances(adj, corners);
  for (int i = 0; i < n; ++i) {
    const double side = mesh.region[i] == FaceRegion::kLower ? 1.0 : -1.0;
    const double w = mandible_blend(side * skin.parting_distance_m[i], p.blend_width_m);
    skin.mandible_weight[i] = corner_blend(w, skin.corner_distance_m[i], p.corner_radius_m);
    skin.inner_W[i] = mesh.vertices_W[i] - p.thickness_m * normals[i];
  }
  if (p.blend_field == BlendField::kHarmonic) {
    skin.mandible_weight = harmonic_field(mesh, adj, slit_vertices(boundary, corners), skin, p);
  }

  skin.translate_share = translate_shares(mesh, p);
  skin.translate_point_S = p.chin_point_m;
  skin.neck_share = neck_shares(mesh, p);
  skin.neck_scale_S = p.neck_scale;
  skin.model.mass_kg = lumped_masses(mesh, p);
  skin.model.node_damping = p.node_damping;
  skin.model.gravity = p.gravity;
  for (const auto& [a, b] : edges) {
    const double scale =
        modiolus_scale(0.5 * (skin.corner_distance_m[a] + skin.corner_distance_m[b]), p);
    add_spring(skin, a, b, scale * p.edge_ks, scale * p.edge_kd);
  }
  skin.edge_springs = static_cast<int>(edges.size());
  skin.flap_springs = add_flap_springs(mesh, p, skin);
  skin.seal_springs = add_lip_seal(mesh, edges, p, skin);
  // At most two anchors per inner point reached on each frame family in use (turning,
  // translating, neck): reserved, so the 36 000 of the default face are not copied at
  // every regrowth.
  std::size_t inner_points = 0;
  for (int i = 0; i < n; ++i) inner_points += 1 + adj[i].size();
  const std::size_t families = skin.translate_share.empty() ? 1 : (skin.neck_share.empty() ? 2 : 3);
  skin.model.anchors.reserve(2 * families * inner_points);
  for (int i = 0; i < n; ++i) {
    const double scale = anchor_area_scale(skin.model.mass_kg[i], p);
    add_anchor_pair(skin, i, i, p, scale);
    for (const auto& [j, len] : adj[i]) add_anchor_pair(skin, i, j, p, scale);
  }
  finalize_skin_model(skin.model);
  return skin;
}

}  // namespace jawsim
