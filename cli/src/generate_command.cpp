// `uamp generate [--family F] [--count N] [--seed S] [--out DIR]`: reproducible random tasks
// (uamp/bench/generator.h), written as task documents.

#include <filesystem>
#include <iostream>
#include <string>

#include "command.h"
#include "generated_suite.h"
#include "output_file.h"
#include "uamp/proto/task.h"

namespace uamp::cli {
namespace {

namespace fs = std::filesystem;

class GenerateCommand : public Command {
 public:
  CLI::App* Define(CLI::App& app) override {
    CLI::App* sub = app.add_subcommand("generate", "Write reproducible random tasks from a seed");
    sub->add_option("--family", family_,
                    "cabinet, drawer, tables, partnet, goto, or all (the families in turn)")
        ->check(CLI::IsMember({"all", "cabinet", "drawer", "tables", "partnet", "goto"}))
        ->capture_default_str();
    sub->add_option("--count", count_, "Tasks to write")
        ->check(CLI::Range(1, 100000))
        ->capture_default_str();
    sub->add_option("--seed", seed_, "Seed of the first task")->capture_default_str();
    sub->add_option("--out", out_, "Output folder")->capture_default_str();
    sub->footer(
        "Families: cabinet (open the door, put the toy on the shelf, close it), drawer (the same\n"
        "with the chest of drawers), tables (pick the toy from one table, place it on another\n"
        "through a window or around pillars), partnet (open the PartNet-Mobility door; needs\n"
        "the assets in ../shared/assets/partnet-mobility next to the data folder), goto (fly\n"
        "across a cluttered room). Each task's layout (placements, yaw, heights, obstacles,\n"
        "start pose) is drawn from its seed, checked against the family's clearance rules and\n"
        "redrawn when one fails; the whole scene is then placed anywhere within +-1 km and turned\n"
        "by any yaw. The same family and seed always give the same task.\n"
        "With --family all, task k (0-based) is family k mod 5 with seed SEED + k / 5 (the tasks\n"
        "of `uamp bench --suite generated`); otherwise the seeds are SEED ... SEED+COUNT-1.\n"
        "Writes DIR/<family>_<seed>.json (uamp.task/1) and prints a line per task: its file,\n"
        "the layouts rejected before it and why, and the drawn values.\n"
        "Exits 0 when every task was written, 2 otherwise (a template that cannot be loaded).");
    return sub;
  }

  int Run() override {
    const planner::GeneratorTemplates templates = LoadGeneratorTemplates(std::cerr);
    if (!CreateOutputFolder(out_, "uamp generate", std::cerr)) return kExitBadInput;
    int status = kExitSuccess;
    for (int k = 0; k < count_; ++k) {
      const planner::GeneratedTask generated =
          family_ == "all"
              ? planner::GenerateSuiteTask(templates, seed_, k)
              : planner::GenerateTask(templates, family_, seed_ + static_cast<std::uint32_t>(k));
      if (!generated.task) {
        std::cerr << "uamp generate: " << generated.family << " seed " << generated.seed << ": "
                  << generated.error << "\n";
        status = kExitBadInput;
        continue;
      }
      const fs::path path = fs::path(out_) / (generated.task->name + ".json");
      if (const auto error =
              WriteFileAtomically(path.string(), proto::TaskToJson(*generated.task))) {
        std::cerr << "uamp generate: cannot write " << *error << "\n";
        return kExitBadInput;
      }
      std::cout << path.string() << ": " << generated.rejections.size() << " layout(s) rejected";
      if (!generated.rejections.empty()) {
        std::cout << " (the last: " << generated.rejections.back() << ")";
      }
      std::cout << "; " << generated.description << "\n";
    }
    return status;
  }

 private:
  std::string family_ = "all";
  int count_ = 5;
  std::uint32_t seed_ = 1;
  std::string out_ = "generated";
};

}  // namespace

UAMP_REGISTER_COMMAND(GenerateCommand, 450)

}  // namespace uamp::cli
