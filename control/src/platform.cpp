#include "uamp/control/platform.h"

#include <cmath>
#include <stdexcept>

#include "uamp/model/demand.h"
#include "uamp/model/kinematics.h"
#include "uamp/model/math.h"

namespace uamp::control {
namespace {

using planner::Joint;
using planner::JointType;
using planner::Model;

constexpr double kGeometryTolerance = 1e-6;

bool IsRevolute(JointType type) {
  return type == JointType::kRevolute || type == JointType::kContinuous;
}

// Links in the subtree rooted at `link` (itself included), skipping the subtree rooted at `stop`.
void CollectSubtree(const Model& model, int link, int stop, std::vector<int>* out) {
  if (link == stop) return;
  out->push_back(link);
  for (int j : model.link(link).child_joints) {
    CollectSubtree(model, model.joint(j).child_link, stop, out);
  }
}

MassProperties LinkMassProperties(const planner::Link& link) {
  MassProperties p;
  p.mass = link.inertial.mass;
  p.p_FCm = link.inertial.p_LCm;
  p.I_Cm_F = link.inertial.I_Cm_L;
  return p;
}

// Mass properties of `links` expressed in frame F, given the world pose of F and of every link.
MassProperties Lump(const Model& model, const std::vector<int>& links, const Eigen::Isometry3d& X_WF,
                    const planner::KinematicsData& kinematics) {
  MassProperties total;
  const Eigen::Isometry3d X_FW = X_WF.inverse();
  for (int l : links) {
    total.Add(LinkMassProperties(model.link(l)).Transformed(X_FW * kinematics.X_WL[l]));
  }
  return total;
}

// True when every joint on the path from `from` up to `to` is fixed.
bool RigidlyAttached(const Model& model, int from, int to) {
  if (!model.IsAncestorOrSelf(to, from)) return false;
  for (int j : model.PathToAncestor(from, to)) {
    if (model.joint(j).type != JointType::kFixed) return false;
  }
  return true;
}

AngleLimits ReadLimits(const Joint& joint, double default_rate) {
  AngleLimits limits;
  limits.lower = joint.limits.lower;
  limits.upper = joint.limits.upper;
  limits.rate = joint.limits.velocity > 0.0 ? joint.limits.velocity : default_rate;
  if (!(limits.lower <= 0.0 && limits.upper >= 0.0)) {
    throw std::invalid_argument("gimbal joint '" + joint.name + "' must allow the angle 0 (limits [" +
                                std::to_string(limits.lower) + ", " +
                                std::to_string(limits.upper) + "])");
  }
  return limits;
}

}  // namespace

bool AngleLimits::unbounded() const { return upper - lower >= 2.0 * M_PI - 1e-9; }

void MassProperties::Add(const MassProperties& other) {
  const double total = mass + other.mass;
  if (!(total > 0.0)) {
    I_Cm_F += other.I_Cm_F;
    return;
  }
  const Eigen::Vector3d c = (mass * p_FCm + other.mass * other.p_FCm) / total;
  const auto shift = [](double m, const Eigen::Vector3d& r) -> Eigen::Matrix3d {
    return m * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
  };
  I_Cm_F = I_Cm_F + shift(mass, p_FCm - c) + other.I_Cm_F + shift(other.mass, other.p_FCm - c);
  p_FCm = c;
  mass = total;
}

MassProperties MassProperties::Transformed(const Eigen::Isometry3d& X_GF) const {
  MassProperties p;
  p.mass = mass;
  p.p_FCm = X_GF * p_FCm;
  p.I_Cm_F = X_GF.linear() * I_Cm_F * X_GF.linear().transpose();
  return p;
}

Eigen::Matrix3d MassProperties::InertiaAboutOrigin() const {
  return I_Cm_F + mass * (p_FCm.squaredNorm() * Eigen::Matrix3d::Identity() -
                          p_FCm * p_FCm.transpose());
}

PlatformModel PlatformModel::FromModel(const Model& model, const PlatformOptions& options) {
  if (!model.finalized()) throw std::invalid_argument("the platform model must be finalized");
  const auto base = model.FindLink(options.base_link);
  if (!base) {
    throw std::invalid_argument("model '" + model.name() + "' has no link '" + options.base_link +
                                "'");
  }
  if (*base != model.root_link()) {
    throw std::invalid_argument("link '" + options.base_link + "' must be the root of model '" +
                                model.name() + "' (the root is '" +
                                model.link(model.root_link()).name + "')");
  }
  const QuadcopterParameters& quad = options.quadcopter;
  if (!(quad.motor_max_thrust > 0.0 && quad.motor_arm_length > 0.0 &&
        quad.yaw_moment_coefficient > 0.0 && quad.downwash_radius >= 0.0)) {
    throw std::invalid_argument(
        "quadcopter parameters must be positive (motor thrust, arm length, yaw coefficient) and "
        "the downwash radius non-negative");
  }
  if (!(options.default_gimbal_rate > 0.0 && options.thrust_rate > 0.0 &&
        options.min_thrust >= 0.0 && options.min_thrust < kMotorsPerGenerator * quad.motor_max_thrust)) {
    throw std::invalid_argument(
        "gimbal and thrust rates must be positive and 0 ≤ min_thrust < the generator's maximum");
  }

  PlatformModel platform;
  platform.options_ = options;
  platform.quadcopter_ = quad;
  platform.mass_ = model.TotalMass();
  if (!(platform.mass_ > 0.0)) {
    throw std::invalid_argument("model '" + model.name() + "' has no mass");
  }

  planner::KinematicsData kinematics = planner::MakeKinematicsData(model);
  planner::CalcForwardKinematics(model, Eigen::Isometry3d::Identity(), model.HomePositions(),
                                 &kinematics);

  // --- Generators.
  for (int i = 0; i < kNumGenerators; ++i) {
    Generator& g = platform.generators_[i];
    g.name = "gen" + std::to_string(i + 1);
    const auto tilt = model.FindJoint(g.name + "_tilt");
    const auto twist = model.FindJoint(g.name + "_twist");
    if (!tilt || !twist) {
      throw std::invalid_argument("model '" + model.name() + "' lacks joint '" + g.name +
                                  (tilt ? "_twist'" : "_tilt'") +
                                  " (every generator needs gen<i>_tilt and gen<i>_twist)");
    }
    const Joint& jt = model.joint(*tilt);
    const Joint& jw = model.joint(*twist);
    if (!IsRevolute(jt.type) || !IsRevolute(jw.type) || jt.mimic || jw.mimic) {
      throw std::invalid_argument("gimbal joints of " + g.name + " must be revolute, not mimic");
    }
    if (!RigidlyAttached(model, jt.parent_link, *base)) {
      throw std::invalid_argument("joint '" + jt.name + "' must hang from '" + options.base_link +
                                  "' through fixed joints only");
    }
    if ((jt.axis_J - Eigen::Vector3d::UnitX()).norm() > kGeometryTolerance) {
      throw std::invalid_argument("joint '" + jt.name +
                                  "' must rotate about its frame's x axis (R_i = R_BA Rx(α) Ry(β))");
    }
    if ((jw.axis_J - Eigen::Vector3d::UnitY()).norm() > kGeometryTolerance) {
      throw std::invalid_argument("joint '" + jw.name +
                                  "' must rotate about its frame's y axis (R_i = R_BA Rx(α) Ry(β))");
    }
    if (jw.parent_link != jt.child_link) {
      throw std::invalid_argument("joint '" + jw.name + "' must be the child of '" + jt.name + "'");
    }
    if (!jt.X_JC.isApprox(Eigen::Isometry3d::Identity(), kGeometryTolerance) ||
        !jw.X_PJ.isApprox(Eigen::Isometry3d::Identity(), kGeometryTolerance) ||
        !jw.X_JC.isApprox(Eigen::Isometry3d::Identity(), kGeometryTolerance)) {
      throw std::invalid_argument("the gimbal axes of " + g.name +
                                  " must intersect: joint '" + jw.name +
                                  "' needs an identity origin in '" +
                                  model.link(jt.child_link).name + "'");
    }
    g.tilt_joint = *tilt;
    g.twist_joint = *twist;
    const Eigen::Isometry3d X_BA = kinematics.X_WL[jt.parent_link] * jt.X_PJ;
    g.p_BG = X_BA.translation();
    g.R_BA = X_BA.linear();
    g.psi = std::atan2(g.R_BA(1, 0), g.R_BA(0, 0));
    g.tilt = ReadLimits(jt, options.default_gimbal_rate);
    g.twist = ReadLimits(jw, options.default_gimbal_rate);
    g.twist.lower = std::max(g.twist.lower, -0.5 * M_PI);
    g.twist.upper = std::min(g.twist.upper, 0.5 * M_PI);
    g.min_thrust = options.min_thrust;
    g.max_thrust = kMotorsPerGenerator * quad.motor_max_thrust;
    g.thrust_rate = options.thrust_rate;
    std::vector<int> rotor_links;
    CollectSubtree(model, jw.child_link, -1, &rotor_links);
    for (int l : rotor_links) {
      if (l != jw.child_link && !RigidlyAttached(model, l, jw.child_link)) {
        throw std::invalid_argument("link '" + model.link(l).name + "' moves relative to the rotor of " +
                                    g.name);
      }
    }
    g.rotor = Lump(model, rotor_links, kinematics.X_WL[jw.child_link], kinematics);
  }
  for (int i = 0; i < kNumGenerators; ++i) {
    for (int j = 0; j < i; ++j) {
      if ((platform.generators_[i].p_BG - platform.generators_[j].p_BG).norm() < 1e-3) {
        throw std::invalid_argument("generators " + platform.generators_[i].name + " and " +
                                    platform.generators_[j].name + " share a gimbal centre");
      }
    }
  }

  // --- Arm chain.
  if (static_cast<int>(options.arm_joints.size()) > kMaxArmJoints) {
    throw std::invalid_argument("the arm has more than " + std::to_string(kMaxArmJoints) +
                                " joints");
  }
  int previous_body_link = *base;  // The link whose frame moves with the previous body.
  Eigen::Isometry3d X_W_previous = Eigen::Isometry3d::Identity();  // World pose of body k−1's frame.
  std::vector<Eigen::Isometry3d> X_W_body;
  std::vector<int> body_links;
  for (const std::string& name : options.arm_joints) {
    const auto index = model.FindJoint(name);
    if (!index) {
      throw std::invalid_argument("model '" + model.name() + "' has no arm joint '" + name + "'");
    }
    const Joint& joint = model.joint(*index);
    if (joint.mimic ||
        !(IsRevolute(joint.type) || joint.type == JointType::kPrismatic)) {
      throw std::invalid_argument("arm joint '" + name +
                                  "' must be revolute or prismatic and not a mimic joint");
    }
    if (!RigidlyAttached(model, joint.parent_link, previous_body_link)) {
      throw std::invalid_argument(
          "arm joint '" + name + "' must be carried rigidly by '" +
          model.link(previous_body_link).name +
          "' (the arm joints must form a serial chain from the base, in order)");
    }
    ArmBody body;
    body.joint_name = name;
    body.prismatic = joint.type == JointType::kPrismatic;
    const Eigen::Isometry3d X_WJ0 = kinematics.X_WL[joint.parent_link] * joint.X_PJ;
    body.X_PJ = X_W_previous.inverse() * X_WJ0;
    body.axis = joint.axis_J;
    body.limits = joint.limits;
    const Eigen::Isometry3d X_WK = kinematics.X_WL[joint.child_link] * joint.X_JC.inverse();
    platform.arm_.push_back(body);
    platform.arm_joint_indices_.push_back(*index);
    X_W_body.push_back(X_WK);
    body_links.push_back(joint.child_link);
    previous_body_link = joint.child_link;
    X_W_previous = X_WK;
  }
  const int n = platform.num_arm_joints();
  for (int k = 0; k < n; ++k) {
    std::vector<int> links;
    CollectSubtree(model, body_links[k], k + 1 < n ? body_links[k + 1] : -1, &links);
    platform.arm_[k].inertia = Lump(model, links, X_W_body[k], kinematics);
  }
  std::vector<int> fixed_links;
  CollectSubtree(model, *base, n > 0 ? body_links[0] : -1, &fixed_links);
  platform.fixed_part_ = Lump(model, fixed_links, Eigen::Isometry3d::Identity(), kinematics);
  return platform;
}

void PlatformModel::CalcMassProperties(const Eigen::Ref<const Eigen::VectorXd>& q_arm,
                                       Eigen::Vector3d* p_BC, Eigen::Matrix3d* I_BO) const {
  UAMP_DEMAND(q_arm.size() == num_arm_joints(), "arm configuration has the wrong size");
  Eigen::Vector3d first_moment = fixed_part_.mass * fixed_part_.p_FCm;
  Eigen::Matrix3d inertia = fixed_part_.InertiaAboutOrigin();
  Eigen::Isometry3d X_BK = Eigen::Isometry3d::Identity();
  for (int k = 0; k < num_arm_joints(); ++k) {
    const ArmBody& body = arm_[k];
    Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
    if (body.prismatic) {
      motion.translation() = body.axis * q_arm[k];
    } else {
      motion.linear() = Eigen::AngleAxisd(q_arm[k], body.axis).toRotationMatrix();
    }
    X_BK = X_BK * body.X_PJ * motion;
    const MassProperties in_B = body.inertia.Transformed(X_BK);
    first_moment += in_B.mass * in_B.p_FCm;
    inertia += in_B.InertiaAboutOrigin();
  }
  *p_BC = first_moment / mass_;
  *I_BO = inertia;
}

Eigen::Vector3d PlatformModel::GravityTorque(const Eigen::Vector3d& p_BC,
                                             const Eigen::Matrix3d& R_WB) const {
  const Eigen::Vector3d g_B = R_WB.transpose() * Eigen::Vector3d(0.0, 0.0, -kGravity);
  return mass_ * p_BC.cross(g_B);
}

Eigen::Matrix<double, 6, 12> PlatformModel::AllocationMatrix() const {
  Eigen::Matrix<double, 6, 12> A;
  for (int i = 0; i < kNumGenerators; ++i) {
    const Generator& g = generators_[i];
    A.block<3, 3>(0, 3 * i) = g.R_BA;
    A.block<3, 3>(3, 3 * i) = planner::Skew(g.p_BG) * g.R_BA;
  }
  return A;
}

Eigen::Vector3d ThrustDirection(double alpha, double beta) {
  return {std::sin(beta), -std::sin(alpha) * std::cos(beta), std::cos(alpha) * std::cos(beta)};
}

Vector6d WrenchFromActuators(const PlatformModel& platform, const std::array<double, 4>& thrust,
                             const std::array<double, 4>& alpha, const std::array<double, 4>& beta) {
  Vector6d u = Vector6d::Zero();
  for (int i = 0; i < kNumGenerators; ++i) {
    const Generator& g = platform.generator(i);
    const Eigen::Vector3d f_B = g.R_BA * (thrust[i] * ThrustDirection(alpha[i], beta[i]));
    u.head<3>() += f_B;
    u.tail<3>() += g.p_BG.cross(f_B);
  }
  return u;
}

}  // namespace uamp::control
