#include "uamp/model/world.h"

#include <stdexcept>

#include "uamp/model/demand.h"

namespace uamp::planner {

int WorldState::FindObject(const std::string& name) const {
  for (int i = 0; i < static_cast<int>(objects.size()); ++i) {
    if (objects[i].name == name) return i;
  }
  return -1;
}

bool WorldState::IsHeld(int object) const {
  for (const HeldObject& h : held) {
    if (h.object == object) return true;
  }
  return false;
}

namespace {

// Pose of link `link` of object `object` in the world.
Eigen::Isometry3d ObjectLinkPose(const WorldState& world, int object, int link, int depth) {
  UAMP_DEMAND(depth <= static_cast<int>(world.objects.size()), "object parents form a cycle");
  const ObjectState& o = world.objects.at(object);
  Eigen::Isometry3d X_W_root = o.X_P_root;
  if (o.parent_object >= 0) {
    X_W_root = ObjectLinkPose(world, o.parent_object, o.parent_link, depth + 1) * o.X_P_root;
  }
  if (link == o.model->root_link()) return X_W_root;
  KinematicsData data = MakeKinematicsData(*o.model);
  CalcForwardKinematics(*o.model, X_W_root, o.q, &data);
  return data.X_WL[link];
}

}  // namespace

Eigen::Isometry3d ObjectRootPose(const WorldState& world, int object) {
  return ObjectLinkPose(world, object, world.objects.at(object).model->root_link(), 0);
}

void CalcObjectLinkPoses(const WorldState& world, int object, KinematicsData* data) {
  const ObjectState& o = world.objects.at(object);
  CalcForwardKinematics(*o.model, ObjectRootPose(world, object), o.q, data);
}

Vkc BuildVkc(const WorldState& world, const ChainRobot& robot, const ChainOptions& options) {
  std::vector<Attachment> attachments;
  for (std::size_t k = 0; k < world.held.size(); ++k) {
    const HeldObject& h = world.held[k];
    const ObjectState& o = world.objects.at(h.object);
    Attachment a;
    a.object_name = o.name;
    a.model = o.model;
    a.grasped_link = h.grasped_link;
    a.attach_to = h.attach_to;
    a.X_TL = h.X_TL;
    a.q = o.q;
    if (k + 1 == world.held.size()) {
      a.movable_joints = options.movable_object_joints;
      if (options.closed_chain) a.X_WB_fixed = ObjectRootPose(world, h.object);
      a.chain_weights = options.chain_weights;
    }
    attachments.push_back(std::move(a));
  }
  // While something is held the gripper keeps its grip.
  return Vkc::Build(robot, world.robot_q, attachments,
                    options.base_limits ? *options.base_limits : world.base_limits,
                    !world.held.empty(), options.frozen_robot_joints);
}

Eigen::VectorXd CurrentConfiguration(const WorldState& world, const Vkc& vkc) {
  std::vector<Eigen::VectorXd> object_q;
  for (const HeldObject& h : world.held) object_q.push_back(world.objects.at(h.object).q);
  return vkc.ToConfiguration(world.X_W_base, world.robot_q, object_q, world.base_angles);
}

void ApplyConfiguration(const Vkc& vkc, const Eigen::Ref<const Eigen::VectorXd>& x,
                        WorldState* world) {
  std::vector<Eigen::VectorXd> object_q;
  for (const HeldObject& h : world->held) object_q.push_back(world->objects.at(h.object).q);
  vkc.FromConfiguration(x, &world->robot_q, &object_q);
  KinematicsData data = MakeKinematicsData(vkc.model());
  CalcForwardKinematics(vkc.model(), Eigen::Isometry3d::Identity(), x, &data);
  world->X_W_base = data.X_WL[vkc.base_link()];
  for (int b = 0; b < 3; ++b) world->base_angles[b] = x[vkc.base_variables()[3 + b]];
  for (std::size_t k = 0; k < world->held.size(); ++k) {
    ObjectState& o = world->objects.at(world->held[k].object);
    o.q = object_q[k];
    o.parent_object = -1;
    o.parent_link = -1;
    o.X_P_root = data.X_WL[vkc.ObjectLink(static_cast<int>(k), o.model->root_link())];
  }
}

void Grasp(const ChainRobot& robot, int object, int link, WorldState* world,
           const std::string& attach_to) {
  if (object < 0 || object >= static_cast<int>(world->objects.size())) {
    throw std::invalid_argument("no such object to grasp");
  }
  ObjectState& o = world->objects[object];
  if (world->IsHeld(object)) {
    throw std::invalid_argument("object '" + o.name + "' is already held");
  }
  if (link < 0 || link >= o.model->num_links()) {
    throw std::invalid_argument("object '" + o.name + "' has no such link");
  }
  // The tip frame of the chain as it is now (before this object is attached).
  const Vkc vkc = BuildVkc(*world, robot);
  KinematicsData vkc_data = MakeKinematicsData(vkc.model());
  CalcForwardKinematics(vkc.model(), Eigen::Isometry3d::Identity(),
                        CurrentConfiguration(*world, vkc), &vkc_data);
  int tip = vkc.tip_link();
  if (!attach_to.empty()) {
    const auto found = vkc.model().FindLink(attach_to);
    if (!found) throw std::invalid_argument("no link '" + attach_to + "' to attach to");
    tip = *found;
  }
  KinematicsData object_data = MakeKinematicsData(*o.model);
  CalcObjectLinkPoses(*world, object, &object_data);
  const Eigen::Isometry3d X_W_root = object_data.X_WL[o.model->root_link()];
  world->held.push_back(
      HeldObject{object, link, vkc_data.X_WL[tip].inverse() * object_data.X_WL[link], attach_to});
  o.parent_object = -1;
  o.parent_link = -1;
  o.X_P_root = X_W_root;
}

void Release(int parent_object, int parent_link, WorldState* world) {
  if (world->held.empty()) throw std::invalid_argument("nothing is held");
  const int object = world->held.back().object;
  ObjectState& o = world->objects.at(object);
  const Eigen::Isometry3d X_W_root = ObjectRootPose(*world, object);
  if (parent_object >= 0) {
    if (parent_object >= static_cast<int>(world->objects.size())) {
      throw std::invalid_argument("no such parent object");
    }
    for (int p = parent_object; p >= 0; p = world->objects[p].parent_object) {
      if (p == object) {
        throw std::invalid_argument("object '" + o.name + "' cannot be placed into itself");
      }
    }
    const Model& parent_model = *world->objects[parent_object].model;
    if (parent_link < 0 || parent_link >= parent_model.num_links()) {
      throw std::invalid_argument("parent object has no such link");
    }
    KinematicsData data = MakeKinematicsData(parent_model);
    CalcObjectLinkPoses(*world, parent_object, &data);
    o.X_P_root = data.X_WL[parent_link].inverse() * X_W_root;
  } else {
    o.X_P_root = X_W_root;
  }
  o.parent_object = parent_object;
  o.parent_link = parent_object >= 0 ? parent_link : -1;
  world->held.pop_back();
}

}  // namespace uamp::planner
