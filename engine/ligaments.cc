// (body kinematics) => bundle_length, bundle_strain, bundle_force, wrench[kLigamentForce]
// Straight-line bundles between their attachments; the law is engine/ligament.h.
#include "engine/forward.h"
#include "engine/kinematics.h"

namespace genu {

void ComputeLigaments(const Model& model, Workspace& ws) {
  ws.wrench[kLigamentForce].Clear();
  for (size_t i = 0; i < model.ligaments.size(); ++i) {
    const LigamentBundle& lig = model.ligaments[i];
    const Eigen::Vector3d r_o = PointPosition(ws, lig.origin);
    const Eigen::Vector3d r_i = PointPosition(ws, lig.insertion);
    const Eigen::Vector3d d = r_i - r_o;
    const double length = d.norm();
    const Eigen::Vector3d dir = d / length;  // origin -> insertion
    const double rate = dir.dot(PointVelocity(ws, lig.insertion) - PointVelocity(ws, lig.origin));
    const double tension = BlankevoortTension(lig.law, length, rate);
    ws.bundle_length_m[i] = length;
    ws.bundle_rate_m_per_s[i] = rate;
    ws.bundle_strain[i] = (length - lig.law.slack_length_m) / lig.law.slack_length_m;
    ws.bundle_force_N[i] = tension;
    // Tension pulls each end towards the other.
    ws.wrench[kLigamentForce].AddPointForce(lig.origin.body, tension * dir, r_o, ws.body);
    ws.wrench[kLigamentForce].AddPointForce(lig.insertion.body, -tension * dir, r_i, ws.body);
  }
}

}  // namespace genu
