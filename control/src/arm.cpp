#include "uamp/control/arm.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "uamp/model/demand.h"
#include "uamp/model/math.h"

namespace uamp::control {
namespace {

// Spatial algebra in Featherstone's ordering [angular; linear], every quantity in its body frame.
using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;
using planner::Skew;

// Motion transform from frame P to frame K, where K has orientation R and origin p in P.
Matrix6 MotionTransform(const Eigen::Matrix3d& R, const Eigen::Vector3d& p) {
  Matrix6 X = Matrix6::Zero();
  X.topLeftCorner<3, 3>() = R.transpose();
  X.bottomRightCorner<3, 3>() = R.transpose();
  X.bottomLeftCorner<3, 3>() = -R.transpose() * Skew(p);
  return X;
}

// v ×: the motion cross product.
Matrix6 MotionCross(const Vector6& v) {
  Matrix6 X = Matrix6::Zero();
  X.topLeftCorner<3, 3>() = Skew(v.head<3>());
  X.bottomRightCorner<3, 3>() = Skew(v.head<3>());
  X.bottomLeftCorner<3, 3>() = Skew(v.tail<3>());
  return X;
}

// B(h) with B(h) w = w ×* h; skew-symmetric.
Matrix6 MomentumCross(const Vector6& h) {
  Matrix6 B = Matrix6::Zero();
  B.topLeftCorner<3, 3>() = -Skew(h.head<3>());
  B.topRightCorner<3, 3>() = -Skew(h.tail<3>());
  B.bottomLeftCorner<3, 3>() = -Skew(h.tail<3>());
  return B;
}

// Spatial inertia about the frame origin from mass, centre of mass and inertia about it.
Matrix6 SpatialInertia(const MassProperties& p) {
  Matrix6 I = Matrix6::Zero();
  const Eigen::Matrix3d C = Skew(p.p_FCm);
  I.topLeftCorner<3, 3>() = p.I_Cm_F - p.mass * C * C;
  I.topRightCorner<3, 3>() = p.mass * C;
  I.bottomLeftCorner<3, 3>() = -p.mass * C;
  I.bottomRightCorner<3, 3>() = p.mass * Eigen::Matrix3d::Identity();
  return I;
}

struct Kinematics {
  int n = 0;
  std::array<Matrix6, kMaxArmJoints> X;  // ^k X_{k−1}
  std::array<Vector6, kMaxArmJoints> S;  // Joint motion subspace in body k.
  std::array<Eigen::Matrix3d, kMaxArmJoints> R;  // Orientation of body k in k−1.
  std::array<Eigen::Vector3d, kMaxArmJoints> p;  // Origin of body k in k−1.
};

// Orientation R and origin p of body `b` in its parent at joint value q.
void JointPose(const ArmBody& b, double q, Eigen::Matrix3d* R, Eigen::Vector3d* p) {
  *R = b.X_PJ.linear();
  *p = b.X_PJ.translation();
  if (b.prismatic) {
    *p += *R * b.axis * q;
  } else {
    *R = *R * Eigen::AngleAxisd(q, b.axis).toRotationMatrix();
  }
}

void CalcKinematics(const std::vector<ArmBody>& bodies, const Eigen::Ref<const Eigen::VectorXd>& q,
                    Kinematics* k) {
  k->n = static_cast<int>(bodies.size());
  UAMP_DEMAND(q.size() == k->n, "arm configuration has the wrong size");
  for (int i = 0; i < k->n; ++i) {
    const ArmBody& b = bodies[i];
    JointPose(b, q[i], &k->R[i], &k->p[i]);
    k->S[i] = Vector6::Zero();
    if (b.prismatic) {
      k->S[i].tail<3>() = b.axis;
    } else {
      k->S[i].head<3>() = b.axis;
    }
    k->X[i] = MotionTransform(k->R[i], k->p[i]);
  }
}

}  // namespace

ArmDynamics::ArmDynamics(const PlatformModel& platform) : ArmDynamics(platform.arm()) {}

ArmDynamics::ArmDynamics(std::vector<ArmBody> bodies) : bodies_(std::move(bodies)) {
  if (static_cast<int>(bodies_.size()) > kMaxArmJoints) {
    throw std::invalid_argument("the arm has more than " + std::to_string(kMaxArmJoints) +
                                " joints");
  }
  for (ArmBody& b : bodies_) {
    const double norm = b.axis.norm();
    if (!(norm > 1e-12)) throw std::invalid_argument("arm joint '" + b.joint_name + "' has no axis");
    b.axis /= norm;
  }
}

void ArmDynamics::InverseDynamics(const Eigen::Ref<const Eigen::VectorXd>& q,
                                  const Eigen::Ref<const Eigen::VectorXd>& v,
                                  const Eigen::Ref<const Eigen::VectorXd>& a,
                                  const Eigen::Vector3d& g_B, Eigen::Ref<Eigen::VectorXd> tau,
                                  const ArmBaseMotion& base) const {
  const int n = num_joints();
  UAMP_DEMAND(q.size() == n && v.size() == n && a.size() == n && tau.size() == n,
              "arm vector sizes");
  // RNEA with the spatial operators written out on their 3-vector halves [angular; linear]
  // (the 6 × 6 ones are MotionTransform, MotionCross, SpatialInertia, and v ×* = −(v ×)ᵀ):
  //   X v = [Rᵀω; Rᵀ(v − p × ω)],  Xᵀ f = [R n + p × (R f); R f],
  //   v × u = [ω × ω_u; ω × v_u + v × ω_u],  v ×* h = [ω × h_n + v × h_f; ω × h_f],
  //   I v = [I_Cm ω + m c × (v − c × ω); m (v − c × ω)].
  struct Half {
    Eigen::Vector3d w, v;  // angular, linear (or moment, force)
  };
  const auto inertia_times = [](const MassProperties& m, const Half& x) {
    const Eigen::Vector3d slip = x.v - m.p_FCm.cross(x.w);
    return Half{m.I_Cm_F * x.w + m.mass * m.p_FCm.cross(slip), m.mass * slip};
  };
  std::array<Eigen::Matrix3d, kMaxArmJoints> R;
  std::array<Eigen::Vector3d, kMaxArmJoints> p;
  std::array<Half, kMaxArmJoints> f;
  // Base: body velocity [ω; v_O], body acceleration [ω̇; a_O − ω × v_O], minus gravity.
  Half v_parent{base.w_B, base.v_O};
  Half a_parent{base.dw_B, base.a_O - base.w_B.cross(base.v_O) - g_B};
  for (int i = 0; i < n; ++i) {
    const ArmBody& b = bodies_[i];
    JointPose(b, q[i], &R[i], &p[i]);
    Half s{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};  // joint motion subspace
    (b.prismatic ? s.v : s.w) = b.axis;
    const Eigen::Matrix3d Rt = R[i].transpose();
    const Half vj{s.w * v[i], s.v * v[i]};
    const Half vi{Rt * v_parent.w + vj.w, Rt * (v_parent.v - p[i].cross(v_parent.w)) + vj.v};
    const Half ai{Rt * a_parent.w + s.w * a[i] + vi.w.cross(vj.w),
                  Rt * (a_parent.v - p[i].cross(a_parent.w)) + s.v * a[i] + vi.w.cross(vj.v) +
                      vi.v.cross(vj.w)};
    const Half Ia = inertia_times(b.inertia, ai);
    const Half h = inertia_times(b.inertia, vi);
    f[i] = Half{Ia.w + vi.w.cross(h.w) + vi.v.cross(h.v), Ia.v + vi.w.cross(h.v)};
    v_parent = vi;
    a_parent = ai;
  }
  for (int i = n - 1; i >= 0; --i) {
    const ArmBody& b = bodies_[i];
    tau[i] = b.prismatic ? b.axis.dot(f[i].v) : b.axis.dot(f[i].w);
    if (i > 0) {
      const Eigen::Vector3d force = R[i] * f[i].v;
      f[i - 1].w += R[i] * f[i].w + p[i].cross(force);
      f[i - 1].v += force;
    }
  }
}

void ArmDynamics::MassMatrix(const Eigen::Ref<const Eigen::VectorXd>& q,
                             Eigen::Ref<Eigen::MatrixXd> M) const {
  const int n = num_joints();
  UAMP_DEMAND(M.rows() == n && M.cols() == n, "mass matrix size");
  Kinematics k;
  CalcKinematics(bodies_, q, &k);
  // Composite rigid bodies: Ic_i = I_i + Σ over the subtree, in body i's frame.
  std::array<Matrix6, kMaxArmJoints> Ic;
  for (int i = n - 1; i >= 0; --i) {
    Ic[i] = SpatialInertia(bodies_[i].inertia);
    if (i + 1 < n) Ic[i] += k.X[i + 1].transpose() * Ic[i + 1] * k.X[i + 1];
  }
  for (int i = 0; i < n; ++i) {
    Vector6 F = Ic[i] * k.S[i];
    M(i, i) = k.S[i].dot(F);
    for (int j = i; j > 0; --j) {
      F = k.X[j].transpose() * F;
      M(i, j - 1) = M(j - 1, i) = k.S[j - 1].dot(F);
    }
  }
}

void ArmDynamics::CoriolisVector(const Eigen::Ref<const Eigen::VectorXd>& q,
                                 const Eigen::Ref<const Eigen::VectorXd>& v,
                                 Eigen::Ref<Eigen::VectorXd> c) const {
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxArmJoints, 1> zero =
      Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxArmJoints, 1>::Zero(num_joints());
  InverseDynamics(q, v, zero, Eigen::Vector3d::Zero(), c);
}

void ArmDynamics::CoriolisMatrix(const Eigen::Ref<const Eigen::VectorXd>& q,
                                 const Eigen::Ref<const Eigen::VectorXd>& v,
                                 Eigen::Ref<Eigen::MatrixXd> C) const {
  const int n = num_joints();
  UAMP_DEMAND(v.size() == n && C.rows() == n && C.cols() == n, "Coriolis matrix size");
  Kinematics k;
  CalcKinematics(bodies_, q, &k);
  using Jacobian = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kMaxArmJoints>;
  Jacobian J = Jacobian::Zero(6, n);
  Jacobian dJ = Jacobian::Zero(6, n);
  C.setZero();
  for (int i = 0; i < n; ++i) {
    // J_i = X_i J_{i−1} + S_i e_iᵀ;  J̇_i = X_i J̇_{i−1} − (S_i q̇_i) × X_i J_{i−1}.
    const Jacobian XJ = k.X[i] * J;
    dJ = k.X[i] * dJ - MotionCross(k.S[i] * v[i]) * XJ;
    J = XJ;
    J.col(i) = k.S[i];
    const Matrix6 I = SpatialInertia(bodies_[i].inertia);
    const Vector6 vi = J * v;
    C.noalias() += J.transpose() * (I * dJ + MomentumCross(I * vi) * J);
  }
}

void ArmDynamics::Gravity(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Vector3d& g_B,
                          Eigen::Ref<Eigen::VectorXd> G) const {
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxArmJoints, 1> zero =
      Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxArmJoints, 1>::Zero(num_joints());
  InverseDynamics(q, zero, zero, g_B, G);
}

double ArmDynamics::PotentialEnergy(const Eigen::Ref<const Eigen::VectorXd>& q,
                                    const Eigen::Vector3d& g_B) const {
  Kinematics k;
  CalcKinematics(bodies_, q, &k);
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  double energy = 0.0;
  for (int i = 0; i < num_joints(); ++i) {
    p += R * k.p[i];
    R = R * k.R[i];
    const MassProperties& body = bodies_[i].inertia;
    energy -= body.mass * g_B.dot(p + R * body.p_FCm);
  }
  return energy;
}

double ArmDynamics::KineticEnergy(const Eigen::Ref<const Eigen::VectorXd>& q,
                                  const Eigen::Ref<const Eigen::VectorXd>& v) const {
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxArmJoints, kMaxArmJoints> M(
      num_joints(), num_joints());
  MassMatrix(q, M);
  return 0.5 * v.dot(M * v);
}

// ------------------------------------------------------------------------------------------------

ArmController::ArmController(const PlatformModel& platform, const ArmControllerOptions& options)
    : dynamics_(platform), options_(options) {
  const int n = dynamics_.num_joints();
  if (options.gains.size() == 1) {
    gains_.assign(n, options.gains[0]);
  } else if (static_cast<int>(options.gains.size()) == n) {
    gains_ = options.gains;
  } else {
    throw std::invalid_argument("arm controller: " + std::to_string(options.gains.size()) +
                                " gain sets for " + std::to_string(n) + " joints (give 1 or " +
                                std::to_string(n) + ")");
  }
  for (const ThirdOrderGains& g : gains_) {
    // Routh–Hurwitz for s³ + k1 s² + k2 s + k3: all positive and k1 k2 > k3.
    if (!(g.k1 > 0.0 && g.k2 > 0.0 && g.k3 >= 0.0 && g.k1 * g.k2 > g.k3)) {
      throw std::invalid_argument("arm controller gains give an unstable joint loop");
    }
  }
  if (!(options.max_integral >= 0.0 && options.default_max_torque > 0.0)) {
    throw std::invalid_argument("arm controller: integral bound ≥ 0 and torque bound > 0 needed");
  }
  for (const ArmBody& b : dynamics_.bodies()) {
    max_torque_.push_back(b.limits.effort > 0.0 ? b.limits.effort : options.default_max_torque);
  }
}

ArmControllerWorkspace ArmController::MakeWorkspace() const {
  ArmControllerWorkspace ws;
  const int n = dynamics_.num_joints();
  ws.integral.setZero(n);
  return ws;
}

void ArmController::Reset(ArmControllerWorkspace* workspace) const {
  workspace->integral.setZero();
}

void ArmController::Update(const Eigen::Ref<const Eigen::VectorXd>& q,
                           const Eigen::Ref<const Eigen::VectorXd>& v,
                           const Eigen::Ref<const Eigen::VectorXd>& q_r,
                           const Eigen::Ref<const Eigen::VectorXd>& v_r,
                           const Eigen::Ref<const Eigen::VectorXd>& a_r, const Eigen::Vector3d& g_B,
                           double dt, ArmControllerWorkspace* ws, ArmControllerOutput* out) const {
  const int n = dynamics_.num_joints();
  UAMP_DEMAND(q.size() == n && v.size() == n && q_r.size() == n && v_r.size() == n &&
                  a_r.size() == n && ws->integral.size() == n,
              "arm controller vector sizes");
  UAMP_DEMAND(dt > 0.0, "the arm controller period must be positive");
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxArmJoints, 1> a_d(n);
  for (int i = 0; i < n; ++i) {
    const ThirdOrderGains& g = gains_[i];
    a_d[i] = a_r[i] + g.k1 * (v_r[i] - v[i]) + g.k2 * (q_r[i] - q[i]) + g.k3 * ws->integral[i];
  }
  // τ = M q̈_d + (C q̇ + G), the bracket from one RNEA pass with q̈ = q̈_d.
  out->tau.resize(n);
  dynamics_.InverseDynamics(q, v, a_d, g_B, out->tau);
  out->saturated = false;
  for (int i = 0; i < n; ++i) {
    const double bound = max_torque_[i];
    if (std::abs(out->tau[i]) > bound) {
      out->tau[i] = std::clamp(out->tau[i], -bound, bound);
      out->saturated = true;
    }
  }
  // Integrate the error unless the torque saturated (conditional integration).
  if (!out->saturated) {
    for (int i = 0; i < n; ++i) {
      ws->integral[i] = std::clamp(ws->integral[i] + dt * (q_r[i] - q[i]), -options_.max_integral,
                                   options_.max_integral);
    }
  }
}

}  // namespace uamp::control
