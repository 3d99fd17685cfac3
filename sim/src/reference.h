#pragma once

// The vehicle reference from the plan's virtual base joints q = [x y z roll pitch yaw] (intrinsic x-y-z
// Euler angles, R = Rx(roll) Ry(pitch) Rz(yaw), planner/vkc.h) and their time derivatives.

#include <Eigen/Core>

#include "uamp/control/vehicle_controller.h"

namespace uamp::sim {

using BaseColumn = Eigen::Ref<const Eigen::Matrix<double, 6, 1>>;

/// p, v, a in W; R; ω and ω̇ in the reference body axes:
///   ω = φ̇ (cθcψ, −cθsψ, sθ) + θ̇ (sψ, cψ, 0) + ψ̇ (0, 0, 1), and its time derivative.
void ReferenceFromVirtualJoints(const BaseColumn& q, const BaseColumn& qd, const BaseColumn& qdd,
                                control::VehicleReference* reference);

}  // namespace uamp::sim
