#include "model/build_steps.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/kinematics.h"
#include "engine/small_matrix.h"
#include "model/implant_mesh.h"
#include "model/implant_parametric.h"
#include "model/model_builder.h"

namespace genu {
namespace build {
namespace {

// The contact geometry of the implant type (checked by BuildModel).
ImplantGeometry BuildImplantGeometry(const Config& c) {
  if (c.String("implant.type") == "mesh") {
    return BuildMeshImplant(MeshImplantParamsFromConfig(c)).geometry;
  }
  return BuildParametricImplant(ParametricImplantParamsFromConfig(c));
}

// Applies a rigid rotation about the body origin to a cloud and a surface placement.
void RotateCloud(PointCloud& cloud, const Eigen::Matrix3d& R) {
  for (int i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d p = R * Eigen::Vector3d(cloud.x[i], cloud.y[i], cloud.z[i]);
    cloud.x[i] = p.x();
    cloud.y[i] = p.y();
    cloud.z[i] = p.z();
  }
  cloud.UpdateBounds();
}

// Mean length (m) of the bundles between the patella and the tibia, the patellar ligament, at
// q; 0 when the subject has none.
double PatellarLigamentLength(const Model& m, const VectorQ& q) {
  std::array<Mat3<double>, kNumBodies> R;
  std::array<Vec3<double>, kNumBodies> p;
  BodyPoses<double>(m, q.data(), 0.0, R, p);
  auto point = [&](const Attachment& a) -> Eigen::Vector3d {
    return Eigen::Vector3d(p[a.body].x, p[a.body].y, p[a.body].z) + ToEigen(R[a.body]) * a.p_B;
  };
  double sum = 0.0;
  int n = 0;
  for (const LigamentBundle& b : m.ligaments) {
    const bool patellar = (b.origin.body == kPatella && b.insertion.body == kTibia) ||
                          (b.origin.body == kTibia && b.insertion.body == kPatella);
    if (!patellar) continue;
    sum += (point(b.insertion) - point(b.origin)).norm();
    ++n;
  }
  return n > 0 ? sum / n : 0.0;
}

// Zero patella height: the patella translates along its own X (towards the femur is -X)
// until the dome just touches the trochlea.
void TouchTrochlea(const Model& m, VectorQ& q) {
  const ContactPair& pf = m.contacts[m.ContactIndex(ContactRole::kPatellofemoral)];
  const Eigen::Vector3d x_F =
      Eigen::AngleAxisd(q[kPfFlexion], Eigen::Vector3d::UnitZ()) * Eigen::Vector3d::UnitX();
  for (int it = 0; it < 30; ++it) {
    const double d = DeepestPoint(m, pf, q);
    if (std::abs(d) < 1e-7) break;
    VectorQ qp = q;
    qp.segment<3>(kPfTx) += 1e-6 * x_F;
    const double slope = (DeepestPoint(m, pf, qp) - d) / 1e-6;
    if (slope == 0.0) break;
    q.segment<3>(kPfTx) -= (d / slope) * x_F;
  }
}

}  // namespace

PlacementParams ReadPlacement(const Config& c) {
  PlacementParams p;
  p.tibial_slope = c.Number("implant.placement.tibial_slope_deg") * kRadPerDeg;
  p.tibial_varus = c.Number("implant.placement.tibial_varus_deg") * kRadPerDeg;
  p.tibial_rotation = c.Number("implant.placement.tibial_rotation_deg") * kRadPerDeg;
  p.femoral_rotation = c.Number("implant.placement.femoral_rotation_deg") * kRadPerDeg;
  p.patellar_height_mm = c.Number("implant.placement.patellar_height_mm");
  p.youngs_modulus_MPa = c.Number("implant.material.youngs_modulus_MPa");
  p.poisson_ratio = c.Number("implant.material.poisson_ratio");
  p.damping_s_per_m = c.Number("implant.material.damping_s_per_m");
  p.friction_coefficient = c.Number("implant.material.friction_coefficient");
  p.friction_velocity_m_per_s = c.Number("implant.material.friction_velocity_mm_per_s") * 1e-3;
  return p;
}

void BuildImplant(const Config& c, const PlacementParams& p, Model& m, ImplantGeometry& geometry,
                  SharedParts* shared) {
  geometry = shared ? *shared->Implant(SharedParts::ImplantGeometryKey(c),
                                       [&] { return BuildImplantGeometry(c); })
                    : BuildImplantGeometry(c);
  // Surgical placement (MODEL.md §6). Tray: internal/external rotation about Y, then
  // varus (+ lowers the medial side, about -X), then posterior slope (+ raises the anterior
  // edge, about +Z). Femoral component: external rotation (+) about -Y.
  m.R_TI = ToEigen(RotY(p.tibial_rotation) * RotX(-p.tibial_varus) * RotZ(p.tibial_slope));
  m.p_ToIo_T.setZero();
  const Eigen::Matrix3d R_FC = ToEigen(RotY(-p.femoral_rotation));

  const double e_MPa = p.youngs_modulus_MPa;
  const double nu = p.poisson_ratio;
  const double damping = p.damping_s_per_m;
  // Friction of the bearing couple on every articulation (MODEL.md §5.4, docs/contact.md).
  const double mu = p.friction_coefficient;
  const double v_eps = p.friction_velocity_m_per_s;
  // Every articulation of the implant becomes a contact pair: the foundation modulus of the
  // polyethylene layer under it, and the femoral component's rotation applied to whatever of
  // it the femur carries.
  m.contacts.clear();
  for (const Articulation& a : geometry.articulations) {
    ContactPair pair{
        a.name,
        a.role,
        a.cloud_body,
        a.surface_body,
        a.cloud,
        a.surface,
        ContactMaterial::FromLayer(e_MPa * 1e6, nu, geometry.LayerThickness_m(a), damping)};
    pair.material.friction_coefficient = mu;
    pair.material.friction_velocity_m_per_s = v_eps;
    if (a.cloud_body == kFemur) RotateCloud(pair.cloud, R_FC);
    if (a.surface_body == kFemur) {
      pair.surface.R_BS = R_FC * pair.surface.R_BS;
      pair.surface.p_BoSo_B = R_FC * pair.surface.p_BoSo_B;
    }
    m.contacts.push_back(std::move(pair));
  }

  // Insert body: a thin slab on the tray.
  BodyInertia& insert = m.bodies[kInsert];
  insert.mass_kg = 0.0005 * m.body_mass_kg;
  insert.p_BoBcm_B = Eigen::Vector3d(0.0, 0.5 * geometry.insert_thickness_m, 0.0);
  const double r = 0.025;  // m, radius of gyration of a 70 x 50 mm plate
  insert.inertia_Bcm_B = Eigen::Matrix3d::Identity() * insert.mass_kg * r * r;
}

VectorQ PlaceComponents(const PlacementParams& p, const ImplantGeometry& geometry, const Model& m,
                        double flexion, const VectorQ* extension) {
  VectorQ q = VectorQ::Zero();
  q[kKneeFlexion] = flexion;
  const ImplantReferencePoses poses = ReferencePosesOf(geometry);
  const Eigen::Vector3d p_IF = poses.p_IoFo_I;
  const Eigen::Vector3d p_TF = m.p_ToIo_T + m.R_TI * p_IF;
  q[kKneeTx] = p_TF.x();
  q[kKneeTy] = p_TF.y();
  q[kKneeTz] = p_TF.z();
  q[kPfTx] = poses.p_FoPo_F.x();
  q[kPfTy] = poses.p_FoPo_F.y() + p.patellar_height_mm * kMetresPerMm;
  q[kPfTz] = poses.p_FoPo_F.z();

  const ContactPair& lat = m.contacts[m.ContactIndex(ContactRole::kTibiofemoralLateral)];
  const ContactPair& med = m.contacts[m.ContactIndex(ContactRole::kTibiofemoralMedial)];
  // Newton on (lateral depth, medial depth) = 0 over (adduction, ty), finite differences.
  for (int it = 0; it < 30; ++it) {
    const double dl = DeepestPoint(m, lat, q), dm = DeepestPoint(m, med, q);
    if (std::abs(dl) < 1e-7 && std::abs(dm) < 1e-7) break;
    Eigen::Matrix2d J;
    const double h[2] = {1e-5, 1e-6};
    const int idx[2] = {kKneeAdduction, kKneeTy};
    for (int j = 0; j < 2; ++j) {
      VectorQ qp = q;
      qp[idx[j]] += h[j];
      J(0, j) = (DeepestPoint(m, lat, qp) - dl) / h[j];
      J(1, j) = (DeepestPoint(m, med, qp) - dm) / h[j];
    }
    const Eigen::Vector2d step = J.fullPivLu().solve(Eigen::Vector2d(-dl, -dm));
    q[kKneeAdduction] += step[0];
    q[kKneeTy] += step[1];
  }
  const double target = extension ? PatellarLigamentLength(m, *extension) : 0.0;
  if (!extension || target == 0.0 || flexion == 0.0) {
    TouchTrochlea(m, q);
    return q;
  }
  // The patella on the groove at patellar flexion phi (rad, negative as the knee flexes).
  const Eigen::Vector3d axis = geometry.Of(ContactRole::kPatellofemoral).surface.p_BoSo_B;
  const Eigen::Vector3d p0 = extension->segment<3>(kPfTx);
  auto on_groove = [&](double phi) {
    VectorQ g = q;
    g.segment<3>(kPfTx) = axis + Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitZ()) * (p0 - axis);
    g[kPfFlexion] = phi;
    TouchTrochlea(m, g);
    return g;
  };
  // From phi = 0 towards -|flexion| in 1 deg steps, the first step at which the ligament is no
  // longer longer than at extension, then bisection within that step. The length is not
  // monotonic in phi everywhere (the dome meets the trochlea's edges), hence the scan. Where it
  // never gets that short, the step of the smallest difference.
  const double step = kRadPerDeg, span = std::abs(flexion);
  const int steps = static_cast<int>(std::ceil(span / step));
  double best_phi = 0.0, best_gap = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= steps; ++k) {
    const double phi = -std::min(k * step, span);
    const double gap = PatellarLigamentLength(m, on_groove(phi)) - target;
    if (std::abs(gap) < best_gap) {
      best_gap = std::abs(gap);
      best_phi = phi;
    }
    if (gap > 0.0 || k == 0) continue;
    double lo = phi, hi = -std::min((k - 1) * step, span);  // L(lo) <= target < L(hi)
    for (int it = 0; it < 30; ++it) {
      const double mid = 0.5 * (lo + hi);
      (PatellarLigamentLength(m, on_groove(mid)) > target ? hi : lo) = mid;
    }
    return on_groove(0.5 * (lo + hi));
  }
  return on_groove(best_phi);
}

}  // namespace build

double DeepestPoint(const Model& model, const ContactPair& pair, const VectorQ& q) {
  std::array<Mat3<double>, kNumBodies> R;
  std::array<Vec3<double>, kNumBodies> p;
  BodyPoses<double>(model, q.data(), 0.0, R, p);
  const Eigen::Matrix3d R_WB = build::ToEigen(R[pair.surface_body]);
  const Eigen::Matrix3d R_WC = build::ToEigen(R[pair.cloud_body]);
  const Eigen::Vector3d p_WB(p[pair.surface_body].x, p[pair.surface_body].y,
                             p[pair.surface_body].z);
  const Eigen::Vector3d p_WC(p[pair.cloud_body].x, p[pair.cloud_body].y, p[pair.cloud_body].z);
  const Eigen::Matrix3d R_BC = R_WB.transpose() * R_WC;
  const Eigen::Vector3d p_BoCo_B = R_WB.transpose() * (p_WC - p_WB);
  return DeepestPenetration(pair.cloud, pair.surface, R_BC, p_BoCo_B);
}

}  // namespace genu
