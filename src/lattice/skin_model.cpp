#include "jawsim/lattice/skin_model.hpp"

#include <algorithm>
#include <cmath>

namespace jawsim {

bool SkinModel::uses_body(BodyId body) const {
  return std::any_of(anchors.begin(), anchors.end(),
                     [body](const Anchor& a) { return a.body == body; });
}

namespace {
bool same_spring(const Spring& p, const Spring& q) {
  return p.a == q.a && p.b == q.b && p.rest_m == q.rest_m && p.ks == q.ks && p.kd == q.kd;
}
bool same_anchor(const Anchor& p, const Anchor& q) {
  return p.node == q.node && p.body == q.body && p.p_BQ == q.p_BQ && p.rest_m == q.rest_m &&
         p.ks == q.ks && p.kd == q.kd;
}
}  // namespace

bool SkinModel::operator==(const SkinModel& o) const {
  return mass_kg == o.mass_kg && inv_mass == o.inv_mass && node_damping == o.node_damping &&
         gravity == o.gravity && bone_contact == o.bone_contact &&
         std::equal(springs.begin(), springs.end(), o.springs.begin(), o.springs.end(),
                    same_spring) &&
         std::equal(anchors.begin(), anchors.end(), o.anchors.begin(), o.anchors.end(),
                    same_anchor);
}

void finalize_skin_model(SkinModel& model) {
  model.inv_mass.resize(model.mass_kg.size());
  std::transform(model.mass_kg.begin(), model.mass_kg.end(), model.inv_mass.begin(),
                 [](double m) { return 1.0 / m; });
}

double gershgorin_omega_max(const SkinModel& model) {
  // Row i of K for springs at rest length: diagonal sum_j ks_ij (+ anchors), off-
  // diagonal -ks_ij; the Gershgorin disc radius equals the spring part of the
  // diagonal, hence the factor 2 on springs and 1 on anchors.
  std::vector<double> row(model.mass_kg.size(), 0.0);
  for (const Spring& s : model.springs) {
    row[s.a] += 2.0 * s.ks;
    row[s.b] += 2.0 * s.ks;
  }
  for (const Anchor& a : model.anchors) row[a.node] += a.ks;
  double w2 = 0.0;
  for (std::size_t i = 0; i < row.size(); ++i) w2 = std::max(w2, row[i] / model.mass_kg[i]);
  return std::sqrt(w2);
}

}  // namespace jawsim
