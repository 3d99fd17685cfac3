// Fuzzes the task document parser and validator as the server calls it (paths inside a model
// root, the bundled models cached). Properties: ParseTask never throws; a task comes back iff there
// is no problem; every problem has a JSON Pointer ("" or starting with '/') and a message; a valid
// task survives its canonical form, TaskToJson, which parses again without a problem.

#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_util.h"
#include "uamp/proto/task.h"

namespace {

const uamp::proto::TaskContext& ServerContext() {
  static const uamp::proto::TaskContext context = [] {
    uamp::proto::TaskContext c = uamp::proto::ModelRootContext(uamp::fuzz::SourceDir() + "/models");
    c.data_dir = uamp::fuzz::SourceDir();
    c.load_model = uamp::proto::CachingModelLoader(c.data_dir);
    return c;
  }();
  return context;
}

const uamp::proto::TaskContext& FileContext() {
  static const uamp::proto::TaskContext context = [] {
    uamp::proto::TaskContext c;
    c.data_dir = uamp::fuzz::SourceDir();
    c.load_model = ServerContext().load_model;
    return c;
  }();
  return context;
}

void CheckProblems(const uamp::proto::TaskParseResult& result) {
  using uamp::fuzz::Require;
  Require(result.ok() == result.problems.empty(), "a task comes back iff there is no problem");
  for (const auto& list : {result.problems, result.warnings}) {
    for (const uamp::proto::Problem& p : list) {
      Require(p.pointer.empty() || p.pointer[0] == '/', "bad pointer \"" + p.pointer + "\"");
      Require(!p.message.empty(), "empty message at \"" + p.pointer + "\"");
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const uamp::proto::TaskParseResult result = uamp::proto::ParseTask(text, ServerContext());
  CheckProblems(result);
  if (!result.ok()) return 0;
  const std::string canonical = uamp::proto::TaskToJson(*result.task);
  const uamp::proto::TaskParseResult again = uamp::proto::ParseTask(canonical, FileContext());
  CheckProblems(again);
  uamp::fuzz::Require(again.ok(), "the canonical form of a valid task has problems: " +
                                      uamp::proto::FormatProblems(again.problems) + canonical);
  return 0;
}
