// Building the collision world: names, FCL geometry, bounding volumes, the allowed-collision
// matrix and the candidate lists the queries scan.

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "collision_internal.h"
#include "uamp/model/demand.h"

namespace uamp::planner {

using detail::BoundingSphere;
using detail::CollisionWorldData;

const char* AllowedReasonName(AllowedReason reason) {
  switch (reason) {
    case AllowedReason::kStaticPair:
      return "static pair";
    case AllowedReason::kSameLink:
      return "same link";
    case AllowedReason::kSameRigidBody:
      return "same rigid body";
    case AllowedReason::kAdjacent:
      return "adjacent";
    case AllowedReason::kOverlapAtReference:
      return "overlap at reference configuration";
    case AllowedReason::kExplicit:
      return "explicitly allowed";
    case AllowedReason::kNoGeometry:
      return "no geometry";
    case AllowedReason::kSelfCollisionOff:
      return "self-collision off";
  }
  return "unknown";
}

StaticBody MakeStaticBody(std::string name, const Model& model,
                          const std::vector<Eigen::Isometry3d>& X_WL) {
  if (static_cast<int>(X_WL.size()) != model.num_links()) {
    throw std::invalid_argument("static body '" + name + "': " + std::to_string(X_WL.size()) +
                                " link poses for model '" + model.name() + "' with " +
                                std::to_string(model.num_links()) + " links");
  }
  StaticBody body;
  body.name = std::move(name);
  for (int i = 0; i < model.num_links(); ++i) {
    const Link& link = model.link(i);
    if (link.collisions.empty()) continue;
    body.links.push_back(StaticLink{link.name, X_WL[i], link.collisions});
  }
  return body;
}

StaticBody MakeStaticBody(std::string name, const Model& model, const Eigen::Isometry3d& X_WR,
                          const Eigen::Ref<const Eigen::VectorXd>& q) {
  if (!model.finalized()) {
    throw std::invalid_argument("static body '" + name + "': model '" + model.name() +
                                "' is not finalized");
  }
  if (q.size() != model.num_positions()) {
    throw std::invalid_argument("static body '" + name + "': " + std::to_string(q.size()) +
                                " joint values for model '" + model.name() + "' with " +
                                std::to_string(model.num_positions()));
  }
  KinematicsData kinematics = MakeKinematicsData(model);
  CalcForwardKinematics(model, X_WR, q, &kinematics);
  return MakeStaticBody(std::move(name), model, kinematics.X_WL);
}

StaticBody MakeStaticBody(std::string name, const Geometry& geometry,
                          const Eigen::Isometry3d& X_WG) {
  StaticBody body;
  body.name = std::move(name);
  Shape shape;
  shape.geometry = geometry;
  body.links.push_back(StaticLink{"", X_WG, {shape}});
  return body;
}

namespace {

std::string StaticQualifiedName(const StaticBody& body, const StaticLink& link) {
  return link.name.empty() ? body.name : body.name + "/" + link.name;
}

BoundingSphere Transformed(const Eigen::Isometry3d& X, const BoundingSphere& s) {
  return BoundingSphere{X * s.center, s.radius};
}

BoundingSphere Enclosing(const std::vector<BoundingSphere>& spheres) {
  Eigen::AlignedBox3d box;
  for (const BoundingSphere& s : spheres) {
    box.extend(s.center - Eigen::Vector3d::Constant(s.radius));
    box.extend(s.center + Eigen::Vector3d::Constant(s.radius));
  }
  BoundingSphere out;
  out.center = box.center();
  for (const BoundingSphere& s : spheres) {
    out.radius = std::max(out.radius, (s.center - out.center).norm() + s.radius);
  }
  return out;
}

std::string ShapeLabel(const std::string& owner, const Shape& shape, int index) {
  std::string label = owner + ", collision shape " + std::to_string(index);
  if (!shape.name.empty()) label += " ('" + shape.name + "')";
  return label;
}

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int Find(int i) { return parent[i] == i ? i : parent[i] = Find(parent[i]); }
  void Join(int a, int b) { parent[Find(a)] = Find(b); }
};

void Validate(const std::shared_ptr<const Model>& moving, const CollisionWorldOptions& options) {
  if (!moving) throw std::invalid_argument("collision world: no moving model");
  if (!moving->finalized()) {
    throw std::invalid_argument("collision world: moving model '" + moving->name() +
                                "' is not finalized");
  }
  if (!(options.safety_margin >= 0.0) || !std::isfinite(options.safety_margin)) {
    throw std::invalid_argument("collision world: safety margin must be finite and >= 0, got " +
                                std::to_string(options.safety_margin));
  }
  if (options.cylinder_sides < 6) {
    throw std::invalid_argument("collision world: cylinder_sides must be at least 6, got " +
                                std::to_string(options.cylinder_sides));
  }
  if (options.reference_positions.size() != 0 &&
      options.reference_positions.size() != moving->num_positions()) {
    throw std::invalid_argument("collision world: reference configuration has " +
                                std::to_string(options.reference_positions.size()) +
                                " values, moving model '" + moving->name() + "' has " +
                                std::to_string(moving->num_positions()));
  }
  if (!options.reference_positions.allFinite()) {
    throw std::invalid_argument("collision world: reference configuration is not finite");
  }
}

void AddName(CollisionWorldData* data, const std::string& name, CollisionLinkId id) {
  if (!data->by_name.emplace(name, id).second) {
    throw std::invalid_argument("collision world: two links are both named '" + name +
                                "' (qualified names must be unique)");
  }
}

void BuildMoving(CollisionWorldData* data) {
  const Model& model = *data->moving;
  data->slot_of_link.assign(model.num_links(), -1);
  for (int i = 0; i < model.num_links(); ++i) {
    const Link& link = model.link(i);
    AddName(data, link.name, CollisionLinkId{CollisionLinkId::kMovingBody, i});
    detail::MovingLink slot;
    slot.link = i;
    slot.shape_begin = static_cast<int>(data->moving_shapes.size());
    std::vector<BoundingSphere> spheres;
    for (int s = 0; s < static_cast<int>(link.collisions.size()); ++s) {
      const Shape& shape = link.collisions[s];
      const std::string label = ShapeLabel("moving link '" + link.name + "'", shape, s);
      if (shape.geometry.type == GeometryType::kMesh && !shape.geometry.mesh) {
        data->warnings.push_back(label + ": mesh '" + shape.geometry.mesh_file +
                                 "' is not loaded; the shape is left out");
        continue;
      }
      if (!shape.X_LG.matrix().allFinite()) {
        throw std::invalid_argument(label + ": origin is not finite");
      }
      detail::MovingShape ms;
      ms.link = i;
      ms.shape_index = s;
      ms.geometry = detail::MakeShapeGeometry(shape.geometry, data->options.cylinder_sides, label);
      ms.X_LG = shape.X_LG;
      ms.box_half = ms.geometry->box_half;
      ms.sphere_L = Transformed(shape.X_LG, ms.geometry->sphere_G);
      for (const BoundingSphere& piece : ms.geometry->piece_spheres_G) {
        ms.piece_spheres_L.push_back(Transformed(shape.X_LG, piece));
      }
      for (const Eigen::Vector3d& p : ms.geometry->piece_interior_G) {
        ms.piece_interior_L.push_back(shape.X_LG * p);
      }
      spheres.push_back(ms.sphere_L);
      data->moving_shapes.push_back(std::move(ms));
    }
    slot.shape_end = static_cast<int>(data->moving_shapes.size());
    if (slot.shape_end == slot.shape_begin) continue;
    slot.sphere_L = Enclosing(spheres);
    data->slot_of_link[i] = static_cast<int>(data->moving_links.size());
    data->moving_links.push_back(slot);
  }
}

void BuildStatic(CollisionWorldData* data) {
  for (int b = 0; b < static_cast<int>(data->statics.size()); ++b) {
    const StaticBody& body = data->statics[b];
    if (body.name.empty())
      throw std::invalid_argument("collision world: a static body needs a name");
    data->static_link_offset.push_back(static_cast<int>(data->static_links.size()));
    for (int l = 0; l < static_cast<int>(body.links.size()); ++l) {
      const StaticLink& link = body.links[l];
      detail::StaticLinkInfo info;
      info.body = b;
      info.link = l;
      info.qualified_name = StaticQualifiedName(body, link);
      AddName(data, info.qualified_name, CollisionLinkId{b, l});
      if (!link.X_WL.matrix().allFinite()) {
        throw std::invalid_argument("static link '" + info.qualified_name +
                                    "': pose is not finite");
      }
      info.shape_begin = static_cast<int>(data->static_shapes.size());
      Eigen::AlignedBox3d link_box;
      for (int s = 0; s < static_cast<int>(link.collisions.size()); ++s) {
        const Shape& shape = link.collisions[s];
        const std::string label = ShapeLabel("static link '" + info.qualified_name + "'", shape, s);
        if (shape.geometry.type == GeometryType::kMesh && !shape.geometry.mesh) {
          data->warnings.push_back(label + ": mesh '" + shape.geometry.mesh_file +
                                   "' is not loaded; the shape is left out");
          continue;
        }
        if (!shape.X_LG.matrix().allFinite()) {
          throw std::invalid_argument(label + ": origin is not finite");
        }
        detail::StaticShape ss;
        ss.static_link = static_cast<int>(data->static_links.size());
        ss.shape_index = s;
        ss.geometry =
            detail::MakeShapeGeometry(shape.geometry, data->options.cylinder_sides, label);
        ss.X_WG = link.X_WL * shape.X_LG;
        ss.X_WO = ss.X_WG * Eigen::Translation3d(ss.geometry->box_center_G);
        ss.box_half = ss.geometry->box_half;
        const Eigen::Vector3d extent = ss.X_WO.linear().cwiseAbs() * ss.box_half;
        ss.aabb_min = ss.X_WO.translation() - extent;
        ss.aabb_max = ss.X_WO.translation() + extent;
        ss.sphere_W = Transformed(ss.X_WG, ss.geometry->sphere_G);
        for (const BoundingSphere& piece : ss.geometry->piece_spheres_G) {
          ss.piece_spheres_W.push_back(Transformed(ss.X_WG, piece));
        }
        for (const Eigen::Vector3d& p : ss.geometry->piece_interior_G) {
          ss.piece_interior_W.push_back(ss.X_WG * p);
        }
        link_box.extend(ss.aabb_min);
        link_box.extend(ss.aabb_max);
        data->static_shapes.push_back(std::move(ss));
      }
      info.shape_end = static_cast<int>(data->static_shapes.size());
      if (!link_box.isEmpty()) {
        info.aabb_min = link_box.min();
        info.aabb_max = link_box.max();
      }
      data->static_links.push_back(std::move(info));
    }
  }
}

// Every qualified name a pattern matches.
std::vector<CollisionLinkId> Matches(const CollisionWorldData& data, const std::string& pattern) {
  std::vector<CollisionLinkId> out;
  for (const auto& [name, id] : data.by_name) {
    if (detail::GlobMatch(pattern, name)) out.push_back(id);
  }
  return out;
}

std::string WorldSummary(const CollisionWorldData& data) {
  std::string s = "moving model '" + data.moving->name() + "'";
  if (!data.statics.empty()) {
    s += ", static bodies:";
    for (const StaticBody& body : data.statics) s += " " + body.name;
  }
  return s;
}

void BuildAllowedMatrix(CollisionWorldData* data) {
  const Model& model = *data->moving;
  const int n = model.num_links();
  const int num_static = static_cast<int>(data->static_links.size());
  data->moving_reason.assign(static_cast<std::size_t>(n) * n, 0);
  data->static_reason.assign(static_cast<std::size_t>(n) * num_static, 0);
  auto set_moving = [&](int i, int j, AllowedReason r) {
    const std::uint8_t code = static_cast<std::uint8_t>(static_cast<int>(r) + 1);
    if (data->moving_reason[i * n + j] == 0) {
      data->moving_reason[i * n + j] = code;
      data->moving_reason[j * n + i] = code;
    }
  };
  auto set_static = [&](int i, int s, AllowedReason r) {
    std::uint8_t& code = data->static_reason[static_cast<std::size_t>(i) * num_static + s];
    if (code == 0) code = static_cast<std::uint8_t>(static_cast<int>(r) + 1);
  };

  // Rigid bodies: links joined by fixed (or locked passive) joints.
  UnionFind rigid(n);
  for (const Joint& joint : model.joints()) {
    const bool locked =
        joint.type == JointType::kFixed || (data->options.passive_joints_rigid && joint.passive);
    if (locked) rigid.Join(joint.parent_link, joint.child_link);
  }
  // Adjacent links (MoveIt's rule): a link and its nearest ancestor that has geometry, skipping
  // links without geometry in between (joint-only frames such as gimbals or ee_link).
  std::vector<std::pair<int, int>> adjacent;
  for (int c = 0; c < n; ++c) {
    if (data->slot_of_link[c] < 0) continue;
    int p = c;
    do {
      const int joint = model.link(p).parent_joint;
      p = joint < 0 ? -1 : model.joint(joint).parent_link;
    } while (p >= 0 && data->slot_of_link[p] < 0);
    if (p >= 0) adjacent.emplace_back(std::min(c, p), std::max(c, p));
  }
  for (int i = 0; i < n; ++i) {
    set_moving(i, i, AllowedReason::kSameLink);
    for (int j = i + 1; j < n; ++j) {
      if (data->slot_of_link[i] < 0 || data->slot_of_link[j] < 0) {
        set_moving(i, j, AllowedReason::kNoGeometry);
      } else if (rigid.Find(i) == rigid.Find(j)) {
        set_moving(i, j, AllowedReason::kSameRigidBody);
      } else if (std::find(adjacent.begin(), adjacent.end(), std::make_pair(i, j)) !=
                 adjacent.end()) {
        set_moving(i, j, AllowedReason::kAdjacent);
      }
    }
  }
  for (int i = 0; i < n; ++i) {
    for (int s = 0; s < num_static; ++s) {
      const detail::StaticLinkInfo& info = data->static_links[s];
      if (data->slot_of_link[i] < 0 || info.shape_begin == info.shape_end) {
        set_static(i, s, AllowedReason::kNoGeometry);
      }
    }
  }

  // Explicit pairs by name pattern.
  auto static_index = [&](const CollisionLinkId& id) {
    return data->static_link_offset[id.body] + id.link;
  };
  for (const AllowedPair& pair : data->options.allowed_pairs) {
    const std::vector<CollisionLinkId> first = Matches(*data, pair.first);
    const std::vector<CollisionLinkId> second = Matches(*data, pair.second);
    for (const auto* side : {&pair.first, &pair.second}) {
      if ((side == &pair.first ? first : second).empty()) {
        throw std::invalid_argument("allowed pair {'" + pair.first + "', '" + pair.second +
                                    "'}: pattern '" + *side + "' matches no link (" +
                                    WorldSummary(*data) + ")");
      }
    }
    for (const CollisionLinkId& a : first) {
      for (const CollisionLinkId& b : second) {
        if (a.is_moving() && b.is_moving()) {
          if (a.link != b.link) set_moving(a.link, b.link, AllowedReason::kExplicit);
        } else if (a.is_moving()) {
          set_static(a.link, static_index(b), AllowedReason::kExplicit);
        } else if (b.is_moving()) {
          set_static(b.link, static_index(a), AllowedReason::kExplicit);
        }
      }
    }
  }

  if (!data->options.self_collision) {
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) set_moving(i, j, AllowedReason::kSelfCollisionOff);
    }
  }

  // Overlaps at the reference configuration (the root pose does not matter for self pairs).
  if (data->options.allow_overlaps_at_reference && data->options.self_collision) {
    const Eigen::VectorXd q = data->options.reference_positions.size() != 0
                                  ? data->options.reference_positions
                                  : model.HomePositions();
    KinematicsData kinematics = MakeKinematicsData(model);
    CalcForwardKinematics(model, Eigen::Isometry3d::Identity(), q, &kinematics);
    detail::CollisionWorkspaceData ws;  // Only its FCL requests are used here.
    detail::InitRequests(&ws);
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) {
        if (data->moving_reason[i * n + j] != 0) continue;
        const detail::MovingLink& a = data->moving_links[data->slot_of_link[i]];
        const detail::MovingLink& b = data->moving_links[data->slot_of_link[j]];
        bool overlap = false;
        for (int sa = a.shape_begin; sa < a.shape_end && !overlap; ++sa) {
          for (int sb = b.shape_begin; sb < b.shape_end && !overlap; ++sb) {
            const detail::MovingShape& ma = data->moving_shapes[sa];
            const detail::MovingShape& mb = data->moving_shapes[sb];
            overlap =
                detail::NarrowInCollision(*ma.geometry, kinematics.X_WL[i] * ma.X_LG, *mb.geometry,
                                          kinematics.X_WL[j] * mb.X_LG, 0.0, &ws);
          }
        }
        if (overlap) set_moving(i, j, AllowedReason::kOverlapAtReference);
      }
    }
  }
}

void BuildCandidates(CollisionWorldData* data) {
  const int n = data->moving->num_links();
  const int num_static = static_cast<int>(data->static_links.size());
  detail::StaticCandidates& c = data->candidates;
  c.begin.clear();
  for (const detail::MovingLink& slot : data->moving_links) {
    c.begin.push_back(static_cast<int>(c.static_link.size()));
    for (int s = 0; s < num_static; ++s) {
      if (data->static_reason[static_cast<std::size_t>(slot.link) * num_static + s] != 0) continue;
      const detail::StaticLinkInfo& info = data->static_links[s];
      c.static_link.push_back(s);
      c.min_x.push_back(info.aabb_min.x());
      c.min_y.push_back(info.aabb_min.y());
      c.min_z.push_back(info.aabb_min.z());
      c.max_x.push_back(info.aabb_max.x());
      c.max_y.push_back(info.aabb_max.y());
      c.max_z.push_back(info.aabb_max.z());
    }
  }
  c.begin.push_back(static_cast<int>(c.static_link.size()));
  data->self_pairs.clear();
  for (int a = 0; a < static_cast<int>(data->moving_links.size()); ++a) {
    for (int b = a + 1; b < static_cast<int>(data->moving_links.size()); ++b) {
      const int i = data->moving_links[a].link, j = data->moving_links[b].link;
      if (data->moving_reason[i * n + j] == 0) data->self_pairs.push_back({a, b});
    }
  }
  data->num_checked_pairs =
      static_cast<int>(c.static_link.size()) + static_cast<int>(data->self_pairs.size());
}

}  // namespace

CollisionWorld::CollisionWorld(std::shared_ptr<const Model> moving, std::vector<StaticBody> statics,
                               CollisionWorldOptions options) {
  Validate(moving, options);
  auto data = std::make_shared<CollisionWorldData>();
  data->moving = std::move(moving);
  data->statics = std::move(statics);
  data->options = std::move(options);
  BuildMoving(data.get());
  BuildStatic(data.get());
  BuildAllowedMatrix(data.get());
  BuildCandidates(data.get());
  data_ = std::move(data);
}

const Model& CollisionWorld::moving_model() const { return *data_->moving; }
const std::vector<StaticBody>& CollisionWorld::static_bodies() const { return data_->statics; }
const CollisionWorldOptions& CollisionWorld::options() const { return data_->options; }
double CollisionWorld::safety_margin() const { return data_->options.safety_margin; }
int CollisionWorld::num_checked_pairs() const { return data_->num_checked_pairs; }
const std::vector<std::string>& CollisionWorld::warnings() const { return data_->warnings; }

std::string CollisionWorld::QualifiedName(const CollisionLinkId& id) const {
  if (id.is_moving()) return data_->moving->link(id.link).name;
  const StaticBody& body = data_->statics.at(id.body);
  return StaticQualifiedName(body, body.links.at(id.link));
}

std::optional<CollisionLinkId> CollisionWorld::FindLink(const std::string& qualified_name) const {
  auto it = data_->by_name.find(qualified_name);
  if (it == data_->by_name.end()) return std::nullopt;
  return it->second;
}

std::optional<AllowedReason> CollisionWorld::WhyAllowed(const CollisionLinkId& a,
                                                        const CollisionLinkId& b) const {
  const CollisionWorldData& d = *data_;
  const int n = d.moving->num_links();
  auto check = [&](const CollisionLinkId& id) {
    if (id.is_moving()) {
      UAMP_DEMAND(id.link >= 0 && id.link < n, "moving link index out of range");
    } else {
      UAMP_DEMAND(id.body >= 0 && id.body < static_cast<int>(d.statics.size()) && id.link >= 0 &&
                      id.link < static_cast<int>(d.statics[id.body].links.size()),
                  "static link id out of range");
    }
  };
  check(a);
  check(b);
  if (!a.is_moving() && !b.is_moving()) return AllowedReason::kStaticPair;
  std::uint8_t code = 0;
  if (a.is_moving() && b.is_moving()) {
    code = d.moving_reason[a.link * n + b.link];
  } else {
    const CollisionLinkId& m = a.is_moving() ? a : b;
    const CollisionLinkId& s = a.is_moving() ? b : a;
    const int num_static = static_cast<int>(d.static_links.size());
    code = d.static_reason[static_cast<std::size_t>(m.link) * num_static +
                           d.static_link_offset[s.body] + s.link];
  }
  if (code == 0) return std::nullopt;
  return static_cast<AllowedReason>(code - 1);
}

std::optional<AllowedReason> CollisionWorld::WhyAllowed(const std::string& a,
                                                        const std::string& b) const {
  const auto id_a = FindLink(a), id_b = FindLink(b);
  for (const auto& [name, id] : {std::pair{a, id_a}, std::pair{b, id_b}}) {
    if (!id) throw std::invalid_argument("collision world has no link named '" + name + "'");
  }
  return WhyAllowed(*id_a, *id_b);
}

std::string DescribePair(const CollisionWorld& world, int link_a, const CollisionLinkId& b) {
  return world.QualifiedName(CollisionLinkId{CollisionLinkId::kMovingBody, link_a}) + " — " +
         world.QualifiedName(b);
}

}  // namespace uamp::planner
