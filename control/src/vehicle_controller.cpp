#include "uamp/control/vehicle_controller.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "uamp/model/demand.h"
#include "uamp/model/math.h"

namespace uamp::control {
namespace {

void CheckStable(const AxisGains& g, const char* loop) {
  for (int i = 0; i < 3; ++i) {
    // Routh–Hurwitz for s³ + k1 s² + k2 s + k3 (k3 = 0 allowed: no integral action).
    if (!(g.k1[i] > 0.0 && g.k2[i] > 0.0 && g.k3[i] >= 0.0 && g.k1[i] * g.k2[i] > g.k3[i])) {
      throw std::invalid_argument(std::string(loop) + " gains on axis " + std::to_string(i) +
                                  " give an unstable loop (need k1, k2 > 0, k3 ≥ 0, k1 k2 > k3)");
    }
  }
}

// Blended gains k(w) = a + w (b − a), w ∈ [0, 1]: each end stable does not make every blend stable
// (k1 k2 − k3 is quadratic in w, its w² coefficient (b1 − a1)(b2 − a2)); check its minimum.
void CheckBlendStable(const AxisGains& a, const AxisGains& b, const char* loop) {
  for (int i = 0; i < 3; ++i) {
    const double d1 = b.k1[i] - a.k1[i], d2 = b.k2[i] - a.k2[i], d3 = b.k3[i] - a.k3[i];
    const double c0 = a.k1[i] * a.k2[i] - a.k3[i];
    const double c1 = a.k1[i] * d2 + a.k2[i] * d1 - d3;
    const double c2 = d1 * d2;
    auto margin = [&](double w) { return c0 + w * (c1 + w * c2); };
    double worst = std::min(margin(0.0), margin(1.0));
    if (c2 > 0.0) {
      const double vertex = -c1 / (2.0 * c2);
      if (vertex > 0.0 && vertex < 1.0) worst = std::min(worst, margin(vertex));
    }
    if (!(worst > 0.0)) {
      throw std::invalid_argument(std::string(loop) + " gains on axis " + std::to_string(i) +
                                  ": some blend of the two gain sets is unstable (k1 k2 ≤ k3)");
    }
  }
}

}  // namespace

VehicleController::VehicleController(const PlatformModel& platform,
                                     const VehicleControllerOptions& options)
    : allocator_(platform, options.allocation), options_(options) {
  CheckStable(options.position, "position");
  CheckStable(options.attitude, "attitude");
  if (options.attitude_through_tilt) {
    CheckStable(*options.attitude_through_tilt, "attitude (through tilt)");
    CheckBlendStable(options.attitude, *options.attitude_through_tilt, "attitude");
  }
  if (!((options.max_position_integral.array() >= 0.0).all() &&
        (options.max_attitude_integral.array() >= 0.0).all())) {
    throw std::invalid_argument("vehicle controller: integral bounds must be non-negative");
  }
}

VehicleControllerWorkspace VehicleController::MakeWorkspace() const {
  VehicleControllerWorkspace ws;
  ws.allocation = allocator_.MakeWorkspace();
  return ws;
}

void VehicleController::Reset(VehicleControllerWorkspace* ws) const {
  ws->position_integral.setZero();
  ws->attitude_integral.setZero();
  allocator_.Reset(&ws->allocation);
}

void VehicleController::SetActuatorState(const GeneratorCommands& measured,
                                         VehicleControllerWorkspace* ws) const {
  allocator_.SetActuatorState(measured, &ws->allocation);
}

AxisGains VehicleController::AttitudeGains(const Eigen::Vector3d& force_B) const {
  const VehicleControllerOptions& o = options_;
  if (!o.attitude_through_tilt) return o.attitude;
  const double norm = force_B.norm();
  // No force to point (free fall commanded): no preferred way of making torque; keep the tilt
  // gains.
  const double nz2 = norm > 1e-9 ? (force_B.z() / norm) * (force_B.z() / norm) : 0.0;
  const Eigen::Vector3d weight(nz2, nz2, 1.0 - nz2);  // share of the thrust-difference gains
  const AxisGains& tilt = *o.attitude_through_tilt;
  AxisGains g;
  g.k1 = tilt.k1 + weight.cwiseProduct(o.attitude.k1 - tilt.k1);
  g.k2 = tilt.k2 + weight.cwiseProduct(o.attitude.k2 - tilt.k2);
  g.k3 = tilt.k3 + weight.cwiseProduct(o.attitude.k3 - tilt.k3);
  return g;
}

VehicleCommand VehicleController::Update(const VehicleState& x, const VehicleReference& r,
                                         const Eigen::Ref<const Eigen::VectorXd>& q_arm,
                                         double dt_s, VehicleControllerWorkspace* ws) const {
  UAMP_DEMAND(dt_s > 0.0 && std::isfinite(dt_s), "the control period must be positive");
  UAMP_DEMAND(x.p_WB.allFinite() && x.R_WB.allFinite() && x.v_WB.allFinite() &&
                  x.w_BB.allFinite() && q_arm.allFinite(),
              "the measured state must be finite");
  UAMP_DEMAND(r.p_WB.allFinite() && r.R_WB.allFinite() && r.v_WB.allFinite() &&
                  r.a_WB.allFinite() && r.w_BB.allFinite() && r.dw_BB.allFinite(),
              "the reference must be finite");
  const PlatformModel& platform = allocator_.platform();
  const VehicleControllerOptions& o = options_;
  const double m = platform.mass();
  const Eigen::Matrix3d& R = x.R_WB;
  const Eigen::Vector3d& w = x.w_BB;
  VehicleCommand out;

  // Errors.
  out.e_p = r.p_WB - x.p_WB;
  out.e_v = r.v_WB - x.v_WB;
  const Eigen::Matrix3d R_err = R.transpose() * r.R_WB;  // R_WBᵀ R_r
  out.e_R = 0.5 * planner::Vee(R_err - R_err.transpose());
  const Eigen::Vector3d w_r = R_err * r.w_BB;  // Reference rate in B's axes.
  out.e_w = w_r - w;

  // Virtual inputs.
  out.u_v = r.a_WB + o.position.k1.cwiseProduct(out.e_v) + o.position.k2.cwiseProduct(out.e_p) +
            o.position.k3.cwiseProduct(ws->position_integral);
  // The gains follow the commanded force's direction (B's axes): see attitude_through_tilt.
  const AxisGains attitude =
      AttitudeGains(R.transpose() * (out.u_v + Eigen::Vector3d(0.0, 0.0, kGravity)));
  out.u_w = R_err * r.dw_BB - w.cross(w_r) + attitude.k1.cwiseProduct(out.e_w) +
            attitude.k2.cwiseProduct(out.e_R) + attitude.k3.cwiseProduct(ws->attitude_integral);

  // Feedback linearisation with J(q_M) and τ_g(q_M) of the current arm configuration.
  Eigen::Matrix3d I_BO;
  platform.CalcMassProperties(q_arm, &out.p_BC, &I_BO);
  out.wrench_B = CalcPlatformWrench(o.model, m, out.p_BC, I_BO, R, w, out.u_v, out.u_w);

  AllocationResult& a = ws->allocation_result;
  allocator_.Allocate(out.wrench_B, dt_s, &ws->allocation, &a);
  out.generators = a.commands;
  out.status = a.status;
  out.wrench_achieved_B = a.wrench_achieved;
  out.total_thrust = a.total_thrust;
  out.downwash_clearance = a.downwash_clearance;

  // Conditional integration: hold the integrators while the wrench is saturated.
  if (a.status != AllocationStatus::kSaturated) {
    ws->position_integral = (ws->position_integral + dt_s * out.e_p)
                                .cwiseMax(-o.max_position_integral)
                                .cwiseMin(o.max_position_integral);
    ws->attitude_integral = (ws->attitude_integral + dt_s * out.e_R)
                                .cwiseMax(-o.max_attitude_integral)
                                .cwiseMin(o.max_attitude_integral);
  }
  return out;
}

}  // namespace uamp::control
