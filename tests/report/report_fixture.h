#pragma once

// A planned task shared by the report tests: the bundled cabinet task (open the door, put the toy
// on the shelf, close the door), planned once per test program with the real planner.

#include <gtest/gtest.h>

#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "test_util.h"
#include "uamp/planner/task_planner.h"
#include "uamp/proto/task.h"

namespace uamp::test {

struct PlannedTask {
  planner::Task task;
  planner::PlanResult plan;
};

inline const PlannedTask& PlannedCabinet() {
  static const std::unique_ptr<PlannedTask> planned = [] {
    const proto::TaskParseResult parsed =
        proto::ParseTaskFile(SourceDir() + "/examples/cabinet.json");
    if (!parsed.ok())
      throw std::runtime_error("examples/cabinet.json: " + parsed.problems.front().message);
    auto p = std::make_unique<PlannedTask>();
    p->task = *parsed.task;
    p->plan = planner::PlanTask(p->task);
    return p;
  }();
  return *planned;
}

// The JSON document embedded in a report page.
inline nlohmann::json EmbeddedData(const std::string& page) {
  const std::string open = "<script type=\"application/json\" id=\"uamp-data\">";
  const std::size_t begin = page.find(open);
  if (begin == std::string::npos) throw std::runtime_error("no embedded data");
  const std::size_t end = page.find("</script>", begin);
  return nlohmann::json::parse(page.substr(begin + open.size(), end - begin - open.size()));
}

}  // namespace uamp::test
