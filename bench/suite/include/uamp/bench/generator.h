#pragma once

/// @file
/// Reproducible random tasks (`uamp generate`, `uamp bench --suite generated`): five families of
/// manipulation and flight problems, each laid out at random in a local frame L and then placed
/// anywhere in the world W (a translation within ±kGeneratedPlacementRange in x and y, a turn
/// about z in [−π, π)), so that a generated suite measures the planner on scenes that are neither
/// at the origin nor facing +x.
///
/// Families (kGeneratedFamilies):
/// - "cabinet": the bundled cabinet task (open the door, put the toy on the shelf, close it) with
///   the table, the toy on it, the door's opening, the start pose and 0–2 pillars drawn;
/// - "drawer": the same with the bundled chest of drawers (the drawer's opening drawn, the place
///   target moving with it);
/// - "tables": pick the toy from one table and place it on another, through a window in a wall
///   (window position and height drawn) or around 3–7 pillars;
/// - "partnet": open the PartNet-Mobility door (a real asset of many convex pieces) by a drawn
///   angle from a drawn start pose;
/// - "goto": fly from one side of a cluttered room (4–10 pillars and boxes) to the other, start
///   and goal heights and headings drawn.
///
/// A layout is drawn, checked against the family's rules (clearances between the robot's start,
/// the objects, the goals and the obstacles; and the planner's own check of the start pose: no
/// robot link within the safety distance of a scene object) and redrawn when a rule fails: every
/// rejection is kept with its reason. Generation is pure: the same templates, family and seed give
/// the same task.
///
/// Frames: W the world, L a family's layout frame (z up, both); metres and radians.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "uamp/model/task.h"

namespace uamp::planner {

/// The families, in the order a generated suite cycles through them.
inline constexpr const char* kGeneratedFamilies[] = {"cabinet", "drawer", "tables", "partnet",
                                                     "goto"};
inline constexpr int kNumGeneratedFamilies = 5;

/// [m] The layout frame's origin is drawn within ±this in world x and y.
inline constexpr double kGeneratedPlacementRange = 1000.0;

/// Layouts drawn per task before generation gives up (each rejection's reason is kept).
inline constexpr int kMaxLayoutDraws = 200;

/// The loaded tasks the families are built from (their robots, objects and options): the bundled
/// examples/cabinet.json and examples/drawer.json, and bench/generator/partnet_door.json (the
/// PartNet-Mobility door). A family whose template is missing cannot be generated.
struct GeneratorTemplates {
  std::optional<Task> cabinet;  ///< Also the source of the table, the toy and the robot.
  std::optional<Task> drawer;
  std::optional<Task> partnet_door;
};

/// One generated task, or why there is none.
struct GeneratedTask {
  std::string family;
  std::uint32_t seed = 0;
  /// Set when generated. Its name is "<family>_<seed>"; planner.seed and simulation.seed are the
  /// task's seed; its steps are written out (no goals).
  std::optional<Task> task;
  std::string description;  ///< The drawn values of the accepted layout, as a sentence.
  /// The rejected layouts' reasons, in the order drawn (the accepted layout has none).
  std::vector<std::string> rejections;
  std::string error;  ///< Why no task was generated (unknown family, missing template, ...).
};

/// Is `family` one of kGeneratedFamilies?
bool IsGeneratedFamily(const std::string& family);

/// Generates the task of `family` drawn from `seed` (see the file comment). Never throws for a bad
/// family or a missing template: `error` says so.
GeneratedTask GenerateTask(const GeneratorTemplates& templates, const std::string& family,
                           std::uint32_t seed);

/// The k-th task (0-based) of a generated suite of first seed `seed`: family k mod 5, seed
/// seed + k / 5 (so every family gets consecutive seeds).
GeneratedTask GenerateSuiteTask(const GeneratorTemplates& templates, std::uint32_t seed, int k);

/// Why the robot's start pose in `task` is not valid for the planner ("" when it is): a robot link
/// within the task's safety distance of a scene object, or a start joint out of its limits; the
/// check the planner makes before the first step, which the generator's layouts must pass.
std::string StartProblem(const Task& task);

/// `message` with each number replaced by '#' (cut after 160 characters), so that alike failures
/// group together in a summary.
std::string FailureGroup(const std::string& message);

}  // namespace uamp::planner
