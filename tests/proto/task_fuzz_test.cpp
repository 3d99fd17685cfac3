// Property tests of the task parser over many seeded random edits of valid documents: it never throws or
// crashes, every problem points at a value that exists in the document (or at the missing member of an
// existing object), and whatever it accepts the JSON Schema accepts too (the parser is the stricter one).

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "json_schema.h"
#include "task_rules.h"
#include "test_util.h"
#include "uamp/proto/task.h"

namespace uamp::proto {
namespace {

using test::Json;

// Every JSON Pointer of a document, containers included ("" is the root).
void CollectPointers(const Json& value, const std::string& pointer, std::vector<std::string>* pointers) {
  pointers->push_back(pointer);
  if (value.is_object()) {
    for (const auto& [key, member] : value.items()) CollectPointers(member, PointerAppend(pointer, key), pointers);
  } else if (value.is_array()) {
    for (std::size_t i = 0; i < value.size(); ++i) CollectPointers(value[i], PointerAppend(pointer, i), pointers);
  }
}

Json RandomValue(std::mt19937& rng, const std::vector<std::string>& words) {
  switch (std::uniform_int_distribution<int>(0, 9)(rng)) {
    case 0: return Json();
    case 1: return std::uniform_int_distribution<int>(0, 1)(rng) == 1;
    case 2: return std::uniform_int_distribution<int>(-3, 5)(rng);
    case 3: return std::uniform_real_distribution<double>(-3.0, 3.0)(rng);
    case 4: return words[std::uniform_int_distribution<std::size_t>(0, words.size() - 1)(rng)];
    case 5: return Json::array({0, 0, 1});
    case 6: return Json::array();
    case 7: return Json::object();
    case 8: return Json{{"xyz", {1, 2, 3}}, {"quat", {0, 0, 0, 1}}};
    default: return "";
  }
}

// One random edit: replace a value, delete a member or element, add a member, or duplicate an element.
void RandomEdit(std::mt19937& rng, Json* document, const std::vector<std::string>& words) {
  std::vector<std::string> pointers;
  CollectPointers(*document, "", &pointers);
  const std::string pointer = pointers[std::uniform_int_distribution<std::size_t>(0, pointers.size() - 1)(rng)];
  Json& target = pointer.empty() ? *document : (*document)[Json::json_pointer(pointer)];
  switch (std::uniform_int_distribution<int>(0, 3)(rng)) {
    case 0:
      if (!pointer.empty()) target = RandomValue(rng, words);
      break;
    case 1:
      if (!pointer.empty()) {
        const Json::json_pointer p(pointer);
        Json& parent = (*document)[p.parent_pointer()];
        if (parent.is_object()) parent.erase(p.back());
        if (parent.is_array()) parent.erase(static_cast<std::size_t>(std::stoul(p.back())));
      }
      break;
    case 2:
      if (target.is_object()) target[words[std::uniform_int_distribution<std::size_t>(0, words.size() - 1)(rng)]] =
          RandomValue(rng, words);
      break;
    default:
      if (target.is_array() && !target.empty()) target.push_back(target[0]);
      break;
  }
}

TEST(TaskParserProperties, RandomEditsGiveWellFormedProblemsAndAgreeWithTheSchema) {
  const test::JsonSchema schema = test::JsonSchema::FromFile(test::SourceDir() + "/proto/schema/task.schema.json");
  std::vector<Json> bases = {test::BaseTask()};
  for (const char* name : {"drawer", "bulb", "options"}) {
    bases.push_back(Json::parse(test::ReadFile(test::SourceDir() + "/proto/examples/valid/" + name + ".json")));
  }
  // Words that are names somewhere in the documents, so edits often stay meaningful.
  const std::vector<std::string> words = {
      "toy", "cabinet", "floor", "pillar", "door_handle", "door_hinge", "shelf", "pick", "place", "release",
      "move_joint", "goto", "object", "link", "joint", "to", "pose", "xyz", "rpy", "quat", "urdf", "box",
      "size", "name", "RRT", "action", "into", "cabinet/shelf", "package://uamp/models/objects/toy.urdf"};
  TaskContext context = TaskFileContext(test::SourceDir() + "/proto/examples/valid/task.json");
  context.load_model = CachingModelLoader();

  std::mt19937 rng(20240611);
  int accepted = 0;
  const int trials = 1500;
  for (int trial = 0; trial < trials; ++trial) {
    Json document = bases[static_cast<std::size_t>(trial) % bases.size()];
    const int edits = std::uniform_int_distribution<int>(1, 3)(rng);
    for (int e = 0; e < edits; ++e) RandomEdit(rng, &document, words);
    const std::string text = document.dump();
    TaskParseResult result;
    ASSERT_NO_THROW(result = ParseTask(text, context)) << text;
    ASSERT_EQ(result.ok(), result.problems.empty()) << text;
    for (const Problem& problem : result.problems) {
      ASSERT_FALSE(problem.message.empty()) << text;
      EXPECT_NE(problem.message.back(), '.') << FormatProblem(problem);
      // The pointer names an existing value, or a missing member of an existing object.
      const Json::json_pointer p(problem.pointer);
      const bool exists = document.contains(p);
      const bool missing_member =
          !exists && !problem.pointer.empty() && document.contains(p.parent_pointer()) &&
          document[p.parent_pointer()].is_object() && problem.message.find("missing") != std::string::npos;
      EXPECT_TRUE(exists || missing_member) << FormatProblem(problem) << "\n" << text;
    }
    if (result.ok()) {
      ++accepted;
      EXPECT_EQ(schema.Validate(document), std::vector<std::string>{}) << "the parser accepted\n" << text;
    }
  }
  RecordProperty("accepted", accepted);
  // The edits must exercise both outcomes for the property to mean something.
  EXPECT_GT(accepted, trials / 20);
  EXPECT_LT(accepted, trials - trials / 20);
}

}  // namespace
}  // namespace uamp::proto
