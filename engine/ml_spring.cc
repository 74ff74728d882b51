// (femur and insert kinematics) => ml_spring_force_N, wrench[kMlSpringForce]
//
// The rotating hinge's ML spring (MODEL.md §5.5, its bushings): F = -K_ML sum (p_i - p_i0) Poly_i
// between coincident points on the femoral component and the insert, p in the insert frame,
// p0 at t = 0. genu reads Poly as the polyethylene insert's frame and the spring as acting
// along its ML axis Poly_3 (= I_3, the insert's Z) only, one spring per point pair i: with x_i
// the femoral point in ground, p_i its position in the insert frame and p_i0 the insert point it
// coincided with in the initial pose (the placement before settling, Model::q_initial),
//   d_i   = (p_i - p_i0) . I_3                           ML offset, m
//   f_i   = -(K_ML d_i + c_ML d_i_dot)                   N, on the femur along I_3 at x_i
//   d_i_dot = I_3 . (v_femur(x_i) - v_insert(x_i))       the pair's relative ML rate
// and -f_i I_3 on the insert at the same point. With c_ML = 0 this is the gradient of
// V = K_ML / 2 sum d_i^2 (conservative); K_ML in N/m, c_ML in N s/m. Other directions are left
// to the hinge's contacts. ml_spring_force_N is sum f_i, + pushing the femur laterally.
#include "engine/force_elements.h"
#include "engine/workspace.h"

namespace genu {

void ComputeMlSpring(const Model& model, Workspace& ws) {
  BodyWrenches& w = ws.wrench[kMlSpringForce];
  w.Clear();
  ws.ml_spring_force_N = 0.0;
  const MlSpring& s = model.ml_spring;
  if (s.stiffness_N_per_m == 0.0 && s.damping_N_s_per_m == 0.0) return;
  const BodyKinematics& kf = ws.body[kFemur];
  const BodyKinematics& ki = ws.body[kInsert];
  const Eigen::Vector3d n = ki.R_WB.col(2);  // the insert's ML axis, ground
  for (size_t i = 0; i < s.p_FoPoint_F.size(); ++i) {
    const Eigen::Vector3d x = kf.p_WoBo_W + kf.R_WB * s.p_FoPoint_F[i];
    const double d = (ki.R_WB.transpose() * (x - ki.p_WoBo_W) - s.p_IoPoint0_I[i]).z();
    const Eigen::Vector3d v_femur = kf.v_WBo_W + kf.w_WB_W.cross(x - kf.p_WoBo_W);
    const Eigen::Vector3d v_insert = ki.v_WBo_W + ki.w_WB_W.cross(x - ki.p_WoBo_W);
    const double f = -(s.stiffness_N_per_m * d + s.damping_N_s_per_m * n.dot(v_femur - v_insert));
    w.AddPointForce(kFemur, f * n, x, ws.body);
    w.AddPointForce(kInsert, -f * n, x, ws.body);
    ws.ml_spring_force_N += f;
  }
}

}  // namespace genu
