#include "command.h"

#include <algorithm>
#include <utility>

namespace uamp::cli {
namespace {

std::vector<std::pair<int, CommandFactory>>& Registry() {
  static std::vector<std::pair<int, CommandFactory>> registry;
  return registry;
}

}  // namespace

bool RegisterCommand(int order, CommandFactory factory) {
  Registry().emplace_back(order, factory);
  return true;
}

std::vector<std::unique_ptr<Command>> MakeCommands() {
  std::vector<std::pair<int, CommandFactory>> sorted = Registry();
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::unique_ptr<Command>> commands;
  for (const auto& [order, factory] : sorted) commands.push_back(factory());
  return commands;
}

}  // namespace uamp::cli
