#include "engine/workspace.h"

#include <limits>

namespace genu {

void BodyWrenches::Clear() {
  for (int b = 0; b < kNumBodies; ++b) {
    force_N[b].setZero();
    moment_N_m[b].setZero();
  }
}

void BodyWrenches::AddPointForce(int body, const Eigen::Vector3d& f, const Eigen::Vector3d& r,
                                 const std::array<BodyKinematics, kNumBodies>& kin) {
  force_N[body] += f;
  moment_N_m[body] += (r - kin[body].p_WoBo_W).cross(f);
}

VectorQ ProjectWrenches(const std::array<BodyKinematics, kNumBodies>& kin, const BodyWrenches& w) {
  VectorQ out = VectorQ::Zero();
  for (int b = 0; b < kNumBodies; ++b) {
    out.noalias() += kin[b].J_o.transpose() * w.force_N[b];
    out.noalias() += kin[b].J_w.transpose() * w.moment_N_m[b];
  }
  return out;
}

void ActiveMassFactor::compute(const std::array<bool, kNq>& active, const MatrixQ& M) {
  n_ = 0;
  for (int i = 0; i < kNq; ++i) {
    if (active[i]) index_[n_++] = i;
  }
  knee_only_ = n_ == kKnee && index_[kKnee - 1] == kKnee - 1;
  if (knee_only_) {
    knee_llt_.compute(M.topLeftCorner<kKnee, kKnee>());
    return;
  }
  Block block(n_, n_);
  for (int j = 0; j < n_; ++j) {
    for (int i = 0; i < n_; ++i) block(i, j) = M(index_[i], index_[j]);
  }
  llt_.compute(block);
}

VectorQ ActiveMassFactor::solve(const VectorQ& f) const {
  VectorQ out = VectorQ::Zero();
  if (knee_only_) {
    out.head<kKnee>() = knee_llt_.solve(f.head<kKnee>());
    return out;
  }
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kNq, 1> f_active(n_);
  for (int i = 0; i < n_; ++i) f_active[i] = f[index_[i]];
  f_active = llt_.solve(f_active).eval();
  for (int i = 0; i < n_; ++i) out[index_[i]] = f_active[i];
  return out;
}

Workspace::Workspace(const Model& model) {
  const size_t nl = model.ligaments.size(), nm = model.muscles.size();
  bundle_length_m.assign(nl, 0.0);
  bundle_rate_m_per_s.assign(nl, 0.0);
  bundle_strain.assign(nl, 0.0);
  bundle_force_N.assign(nl, 0.0);
  fibre_length_m.assign(nm, 0.0);
  fibre_force_N.assign(nm, 0.0);
  fibre_wrap_angle_rad.assign(nm, 0.0);
  contact.resize(model.contacts.size());
  contact_scratch.reserve(model.contacts.size());
  for (const ContactPair& pair : model.contacts) contact_scratch.emplace_back(pair.cloud.size());
  q = model.q_initial;
  u.setZero();
  quadriceps_force_N = model.initial_quadriceps_force_N;
  // Stages that have not run leave NaN behind, so misuse shows.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  qacc.setConstant(nan);
  mass_matrix.setConstant(nan);
  for (BodyWrenches& w : wrench) w.Clear();
  wrench_quadriceps_unit.Clear();
}

}  // namespace genu
