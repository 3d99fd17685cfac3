#include "uamp/bench/generator.h"

#include <cmath>
#include <cstdio>
#include <functional>
#include <sstream>
#include <utility>

#include "scene_parts.h"
#include "uamp/bench/benchmark.h"
#include "uamp/collision/checker.h"
#include "uamp/collision/collision.h"
#include "uamp/model/task_transform.h"
#include "uamp/model/world.h"
#include "uamp/model_io/scene.h"

namespace uamp::planner {

namespace {

using suite_detail::BoxObject;
using suite_detail::Draw;
using suite_detail::Fixed;
using suite_detail::Yaw;

// A layout under construction: the task in the layout frame L, the drawn values, and the
// positions a rule keeps apart (name, horizontal position in L, the radius it keeps clear [m]).
struct Layout {
  Task task;
  std::ostringstream what;
  struct Keep {
    std::string name;
    Eigen::Vector2d p_L;
    double radius_m;
  };
  std::vector<Keep> keep;
  std::string rejection;  // the first rule that failed; empty: accepted so far

  void Reject(const std::string& reason) {
    if (rejection.empty()) rejection = reason;
  }
  // Adds `name` at p_L, rejecting the layout when it is within the sum of the radii of a position
  // already kept.
  void KeepApart(const std::string& name, const Eigen::Vector2d& p_L, double radius_m) {
    for (const Keep& k : keep) {
      const double d = (p_L - k.p_L).norm();
      if (d < radius_m + k.radius_m) {
        Reject(name + " is " + Fixed(d, 2) + " m from " + k.name + " (at least " +
               Fixed(radius_m + k.radius_m, 2) + " m)");
      }
    }
    keep.push_back({name, p_L, radius_m});
  }
};

Eigen::Isometry3d Pose(double x, double y, double z, double yaw) {
  Eigen::Isometry3d X = Yaw(yaw);
  X.translation() << x, y, z;
  return X;
}

const SceneObject* Part(const Task& task, const std::string& name) { return task.FindObject(name); }

SceneObject* MutablePart(Task& task, const std::string& name) {
  for (SceneObject& object : task.scene) {
    if (object.name == name) return &object;
  }
  return nullptr;
}

SceneObject Pillar(const std::string& name, const Eigen::Vector2d& p_L, double radius_m) {
  SceneObject pillar;
  pillar.name = name;
  pillar.kind = ObjectKind::kCylinder;
  pillar.radius = radius_m;
  pillar.length = 2.5;
  pillar.X_WO.translation() << p_L.x(), p_L.y(), 1.25;
  return pillar;
}

std::string Xyz(const Eigen::Vector3d& p) {
  return "(" + Fixed(p.x(), 2) + ", " + Fixed(p.y(), 2) + ", " + Fixed(p.z(), 2) + ")";
}

// The robot's start: position and heading drawn in the given ranges [m, rad].
void DrawStart(Layout& layout, Draw& draw, Eigen::Vector2d x_range, Eigen::Vector2d y_range,
               Eigen::Vector2d z_range) {
  const Eigen::Vector3d p(draw.Uniform(x_range[0], x_range[1]),
                          draw.Uniform(y_range[0], y_range[1]),
                          draw.Uniform(z_range[0], z_range[1]));
  const double yaw = draw.Uniform(-M_PI, M_PI);
  layout.task.start.X_WB = Pose(p.x(), p.y(), p.z(), yaw);
  layout.task.start.joints.clear();
  layout.what << "start " << Xyz(p) << " yaw " << Fixed(yaw, 2) << "; ";
  layout.KeepApart("the start", p.head<2>(), 0.55);
}

// `count` pillars of radius 0.1 m drawn in the box [x0, x1] × [y0, y1] of L, each clear of every
// kept position.
void DrawPillars(Layout& layout, Draw& draw, int count, Eigen::Vector2d x_range,
                 Eigen::Vector2d y_range) {
  for (int k = 0; k < count; ++k) {
    const Eigen::Vector2d p(draw.Uniform(x_range[0], x_range[1]),
                            draw.Uniform(y_range[0], y_range[1]));
    const std::string name = "pillar" + std::to_string(k);
    layout.KeepApart(name, p, 0.45);
    layout.task.scene.push_back(Pillar(name, p, 0.1));
    layout.what << name << " at (" << Fixed(p.x(), 2) << ", " << Fixed(p.y(), 2) << "); ";
  }
}

// The cabinet and drawer families: the template's container at its pose, the table and the toy
// on it drawn, the opening drawn (`joint_step`: the index of the opening move_joint step), the
// place target moved with the opening (`place_moves`: along the container's −x per unit of the
// joint, for a drawer), the start and 0–2 pillars.
void ContainerLayout(Layout& layout, Draw& draw, const std::string& container,
                     Eigen::Vector2d opening_range, double place_moves) {
  Task& task = layout.task;
  const SceneObject* box = Part(task, container);
  SceneObject* table = MutablePart(task, "table");
  SceneObject* toy = MutablePart(task, "toy");
  const Eigen::Vector2d p_L_container = box->X_WO.translation().head<2>();
  layout.KeepApart("the " + container, p_L_container, 0.7);
  // What the door sweeps or the drawer pulls out into, in front of the container (its −x side).
  layout.keep.push_back(
      {"the front of the " + container, p_L_container + Eigen::Vector2d(-0.5, -0.15), 0.4});

  const double table_yaw = draw.Uniform(-0.4, 0.4);
  table->X_WO = Pose(draw.Uniform(-0.7, 0.2), draw.Uniform(0.9, 1.7), 0.0, table_yaw);
  layout.KeepApart("the table", table->X_WO.translation().head<2>(), 0.5);
  const Eigen::Vector3d p_T_toy(draw.Uniform(-0.28, 0.28), draw.Uniform(-0.18, 0.18), 0.0);
  const double toy_yaw = draw.Uniform(-M_PI, M_PI);
  toy->X_WO = table->X_WO * Pose(p_T_toy.x(), p_T_toy.y(), 0.752, toy_yaw - table_yaw);
  layout.what << "table at " << Xyz(table->X_WO.translation()) << " yaw " << Fixed(table_yaw, 2)
              << ", toy at " << Xyz(toy->X_WO.translation()) << "; ";

  const double opening = draw.Uniform(opening_range[0], opening_range[1]);
  double nominal = 0.0;
  for (Step& step : task.steps) {
    auto* move = std::get_if<MoveJointStep>(&step);
    if (move && move->to > 0.0) {
      nominal = move->to;
      move->to = opening;
      break;
    }
  }
  for (Step& step : task.steps) {
    if (auto* place = std::get_if<PlaceStep>(&step)) {
      place->X_WO.translation().x() -= place_moves * (opening - nominal);
    }
  }
  layout.what << container << " opened to " << Fixed(opening, 3) << "; ";

  DrawStart(layout, draw, {-1.1, 0.0}, {-0.7, 0.7}, {0.8, 1.4});
  const int pillars = static_cast<int>(draw.Uniform(0.0, 2.999));
  DrawPillars(layout, draw, pillars, {-2.2, 2.2}, {-2.2, 2.2});
}

void CabinetLayout(Layout& layout, Draw& draw) {
  ContainerLayout(layout, draw, "cabinet", {1.4, 1.8}, 0.0);
}

void DrawerLayout(Layout& layout, Draw& draw) {
  ContainerLayout(layout, draw, "chest", {0.2, 0.3}, 1.0);
}

// Two tables on either side of the plane x = 0 of L, with a wall and its window or pillars between.
void TablesLayout(Layout& layout, Draw& draw, const Task& cabinet) {
  Task& task = layout.task;
  const SceneObject table = *Part(cabinet, "table");
  const SceneObject toy = *Part(cabinet, "toy");
  std::optional<PickStep> pick;  // the template's pick of the toy (its link and grasp)
  for (const Step& step : cabinet.steps) {
    const auto* p = std::get_if<PickStep>(&step);
    if (p && p->object == toy.name && !pick) pick = *p;
  }
  task.scene.clear();
  task.steps.clear();

  const bool window = draw.Uniform(0.0, 1.0) < 0.5;
  if (window) {
    const double window_y = draw.Uniform(-0.5, 0.5);
    const double window_z = draw.Uniform(1.0, 1.35);
    for (const SceneObject& part : WindowScene(window_y, window_z)) task.scene.push_back(part);
    layout.what << "wall with a window at y " << Fixed(window_y, 2) << ", z " << Fixed(window_z, 2)
                << "; ";
  } else {
    task.scene.push_back(BoxObject("floor", {8, 8, 0.02}, {0, 0, -0.01}));
  }

  SceneObject from = table;
  from.name = "table_from";
  const double from_yaw = draw.Uniform(-0.4, 0.4);
  from.X_WO = Pose(draw.Uniform(-1.6, -1.1), draw.Uniform(-0.6, 0.6), 0.0, from_yaw);
  SceneObject to = table;
  to.name = "table_to";
  const double to_yaw = draw.Uniform(-0.4, 0.4);
  to.X_WO = Pose(draw.Uniform(1.1, 1.6), draw.Uniform(-0.6, 0.6), 0.0, to_yaw);
  layout.KeepApart("the first table", from.X_WO.translation().head<2>(), 0.5);
  layout.KeepApart("the second table", to.X_WO.translation().head<2>(), 0.5);

  SceneObject object = toy;
  object.X_WO = from.X_WO * Pose(draw.Uniform(-0.28, 0.28), draw.Uniform(-0.18, 0.18), 0.752,
                                 draw.Uniform(-M_PI, M_PI));
  const Eigen::Isometry3d X_L_target =
      to.X_WO *
      Pose(draw.Uniform(-0.25, 0.25), draw.Uniform(-0.15, 0.15), 0.752, draw.Uniform(-M_PI, M_PI));
  layout.what << "tables at " << Xyz(from.X_WO.translation()) << " and "
              << Xyz(to.X_WO.translation()) << ", toy at " << Xyz(object.X_WO.translation())
              << ", target " << Xyz(X_L_target.translation()) << "; ";
  task.scene.push_back(from);
  task.scene.push_back(to);
  task.scene.push_back(object);

  DrawStart(layout, draw, {-2.5, -0.6}, {-1.4, 1.4}, {0.9, 1.4});
  if (!window) {
    DrawPillars(layout, draw, static_cast<int>(draw.Uniform(3.0, 7.999)), {-0.6, 0.6}, {-1.8, 1.8});
  }

  if (!pick) {
    layout.Reject("the cabinet template has no pick of the toy");
    return;
  }
  task.steps.push_back(*pick);
  PlaceStep place;
  place.object = object.name;
  place.X_WO = X_L_target;
  task.steps.push_back(place);
}

void PartnetLayout(Layout& layout, Draw& draw) {
  Task& task = layout.task;
  Eigen::Isometry3d& X_start = task.start.X_WB;
  // The template's start faces the door from its −y side; the start moves along the door, away
  // from it (never towards it: the rotors reach 0.4 m) and up or down, and turns a little.
  const Eigen::Vector3d shift(draw.Uniform(-0.15, 0.15), draw.Uniform(-0.25, 0.0),
                              draw.Uniform(-0.15, 0.15));
  const double turn = draw.Uniform(-0.15, 0.15);
  X_start.translation() += shift;
  X_start.linear() = Yaw(turn).linear() * X_start.linear();
  layout.what << "start moved by " << Xyz(shift) << ", turned by " << Fixed(turn, 2) << "; ";
  const double opening = draw.Uniform(0.35, 0.6);
  for (Step& step : task.steps) {
    if (auto* move = std::get_if<MoveJointStep>(&step)) move->to = opening;
  }
  layout.what << "door opened to " << Fixed(opening, 3) << "; ";
  // The door's origin and the start must keep their distance; a pillar may stand behind the
  // start.
  for (const SceneObject& object : task.scene) {
    if (object.model) layout.KeepApart("the door", object.X_WO.translation().head<2>(), 0.3);
  }
  layout.KeepApart("the start", X_start.translation().head<2>(), 0.55);
  if (draw.Uniform(0.0, 1.0) < 0.5) DrawPillars(layout, draw, 1, {-0.8, 2.2}, {-1.8, -0.9});
}

void GotoLayout(Layout& layout, Draw& draw) {
  Task& task = layout.task;
  task.scene = {BoxObject("floor", {8, 8, 0.02}, {0, 0, -0.01})};
  task.steps.clear();
  DrawStart(layout, draw, {-2.4, -1.8}, {-1.5, 1.5}, {0.8, 1.8});
  const Eigen::Vector3d goal(draw.Uniform(1.8, 2.4), draw.Uniform(-1.5, 1.5),
                             draw.Uniform(0.8, 1.8));
  const double goal_yaw = draw.Uniform(-M_PI, M_PI);
  layout.KeepApart("the goal", goal.head<2>(), 0.55);
  layout.what << "goal " << Xyz(goal) << " yaw " << Fixed(goal_yaw, 2) << "; ";
  const int count = static_cast<int>(draw.Uniform(4.0, 10.999));
  for (int k = 0; k < count; ++k) {
    const Eigen::Vector2d p(draw.Uniform(-1.3, 1.3), draw.Uniform(-1.8, 1.8));
    const bool box = draw.Uniform(0.0, 1.0) < 0.5;
    const std::string name = (box ? "box" : "pillar") + std::to_string(k);
    if (box) {
      const Eigen::Vector3d size(draw.Uniform(0.2, 0.5), draw.Uniform(0.2, 0.5),
                                 draw.Uniform(0.5, 2.2));
      SceneObject object = BoxObject(name, size, Eigen::Vector3d(p.x(), p.y(), 0.5 * size.z()));
      object.X_WO.linear() = Yaw(draw.Uniform(-M_PI, M_PI)).linear();
      layout.KeepApart(name, p, 0.5 * size.head<2>().norm() + 0.2);
      task.scene.push_back(object);
    } else {
      layout.KeepApart(name, p, 0.45);
      task.scene.push_back(Pillar(name, p, 0.1));
    }
    layout.what << name << " at (" << Fixed(p.x(), 2) << ", " << Fixed(p.y(), 2) << "); ";
  }
  GotoStep step;
  step.X_WB = Pose(goal.x(), goal.y(), goal.z(), goal_yaw);
  task.steps.push_back(step);
}

std::uint32_t LayoutSeed(std::uint32_t seed, int family, int draw) {
  std::seed_seq sequence{seed, static_cast<std::uint32_t>(family),
                         static_cast<std::uint32_t>(draw)};
  std::uint32_t out = 0;
  sequence.generate(&out, &out + 1);
  return out;
}

}  // namespace

bool IsGeneratedFamily(const std::string& family) {
  for (const char* name : kGeneratedFamilies) {
    if (family == name) return true;
  }
  return false;
}

GeneratedTask GenerateTask(const GeneratorTemplates& templates, const std::string& family,
                           std::uint32_t seed) {
  GeneratedTask out;
  out.family = family;
  out.seed = seed;
  int index = -1;
  for (int f = 0; f < kNumGeneratedFamilies; ++f) {
    if (family == kGeneratedFamilies[f]) index = f;
  }
  if (index < 0) {
    out.error =
        "unknown family '" + family + "' (families: cabinet, drawer, tables, partnet, goto)";
    return out;
  }
  const std::optional<Task>& base = family == "drawer"    ? templates.drawer
                                    : family == "partnet" ? templates.partnet_door
                                                          : templates.cabinet;
  if (!base) {
    out.error = "the " + family + " family's template task is not loaded";
    return out;
  }
  for (const char* part : {"table", "toy"}) {
    if ((family == "cabinet" || family == "tables") && !Part(*base, part)) {
      out.error = "the cabinet template has no object '" + std::string(part) + "'";
      return out;
    }
  }
  if ((family == "cabinet" && !Part(*base, "cabinet")) ||
      (family == "drawer" &&
       (!Part(*base, "chest") || !Part(*base, "table") || !Part(*base, "toy")))) {
    out.error = "the " + family + " template lacks one of its objects";
    return out;
  }

  for (int d = 0; d < kMaxLayoutDraws; ++d) {
    Draw draw(LayoutSeed(seed, index, d));
    Layout layout;
    layout.task = *base;
    layout.task.goals.clear();
    layout.task.places.clear();
    layout.task.planner.workspace.reset();
    switch (index) {
      case 0:
        CabinetLayout(layout, draw);
        break;
      case 1:
        DrawerLayout(layout, draw);
        break;
      case 2:
        TablesLayout(layout, draw, *templates.cabinet);
        break;
      case 3:
        PartnetLayout(layout, draw);
        break;
      default:
        GotoLayout(layout, draw);
        break;
    }
    if (layout.rejection.empty()) {
      if (const std::string problem = StartProblem(layout.task); !problem.empty())
        layout.Reject("the start is invalid: " + problem);
    }
    if (!layout.rejection.empty()) {
      out.rejections.push_back(layout.rejection);
      continue;
    }
    const Eigen::Vector3d p_WL(draw.Symmetric(kGeneratedPlacementRange),
                               draw.Symmetric(kGeneratedPlacementRange), 0.0);
    const double yaw_WL = draw.Uniform(-M_PI, M_PI);
    Task task = TransformTask(layout.task, PlanarTransform(p_WL, yaw_WL));
    char number[16];
    std::snprintf(number, sizeof number, "%04u", static_cast<unsigned>(seed));
    task.name = family + "_" + number;
    task.planner.seed = seed;
    task.simulation.seed = seed;
    out.description = layout.what.str() + "placed at (" + Fixed(p_WL.x(), 2) + ", " +
                      Fixed(p_WL.y(), 2) + ") m, turned by " + Fixed(yaw_WL, 3) + " rad";
    out.task = std::move(task);
    return out;
  }
  out.error = "every one of " + std::to_string(kMaxLayoutDraws) +
              " layouts was rejected (the first: " + out.rejections.front() + ")";
  return out;
}

std::string StartProblem(const Task& task) {
  try {
    const SceneInstance scene = InstantiateScene(task);
    auto vkc = std::make_shared<const Vkc>(BuildVkc(scene.start, scene.robot));
    std::vector<StaticBody> statics;
    for (int i = 0; i < static_cast<int>(scene.start.objects.size()); ++i) {
      const ObjectState& o = scene.start.objects[i];
      statics.push_back(MakeStaticBody(o.name, *o.model, ObjectRootPose(scene.start, i), o.q));
    }
    CollisionWorldOptions options;
    options.safety_margin = task.planner.safety_distance;
    options.allow_overlaps_at_reference = false;
    options.allowed_pairs = RobotAllowedPairs(scene.robot);
    CollisionWorld world(vkc->shared_model(), std::move(statics), options);
    const ConfigurationChecker checker(vkc, std::move(world));
    return checker.Explain(CurrentConfiguration(scene.start, *vkc));
  } catch (const std::exception& e) {
    return e.what();
  }
}

std::string FailureGroup(const std::string& message) {
  std::string out;
  bool in_number = false;
  for (std::size_t i = 0; i < message.size(); ++i) {
    const char c = message[i];
    const bool sign =
        c == '-' && i + 1 < message.size() && message[i + 1] >= '0' && message[i + 1] <= '9';
    const bool digit = (c >= '0' && c <= '9') || (!in_number && sign) ||
                       ((c == '.' || c == '-' || c == 'e') && in_number);
    if (digit) {
      if (!in_number) out += '#';
      in_number = true;
    } else {
      in_number = false;
      out += c;
    }
  }
  return out.size() > 160 ? out.substr(0, 160) + "…" : out;
}

GeneratedTask GenerateSuiteTask(const GeneratorTemplates& templates, std::uint32_t seed, int k) {
  return GenerateTask(templates, kGeneratedFamilies[k % kNumGeneratedFamilies],
                      seed + static_cast<std::uint32_t>(k / kNumGeneratedFamilies));
}

}  // namespace uamp::planner
