#pragma once

// Generated tasks on the command line: the templates the generator builds from
// (uamp/bench/generator.h), and the generated suite of `uamp bench --suite generated`.

#include <cstdint>
#include <optional>
#include <ostream>
#include <string>

#include "uamp/bench/generator.h"

namespace uamp::cli {

/// Loads the generator's templates from the data folder: examples/cabinet.json,
/// examples/drawer.json and bench/generator/partnet_door.json (which needs the PartNet-Mobility
/// assets next to the repository, ../shared/assets/partnet-mobility). A template that cannot be
/// loaded is left unset and said on `err` (its family then cannot be generated).
planner::GeneratorTemplates LoadGeneratorTemplates(std::ostream& err);

struct GeneratedSuiteOptions {
  int tasks = 200;         ///< Tasks, cycling through the families (GenerateSuiteTask).
  std::uint32_t seed = 1;  ///< The first task seed.
  int jobs = 1;            ///< Tasks planned and flown at once (threads).
  std::string out = "bench-results";
};

/// Generates the suite's tasks, plans each (PlanTask) and flies it in closed loop (Simulate), and
/// writes OUT/generated.md (per family: generated, planned, planned and flown, the rejected
/// layouts, the failure reasons grouped, per-step planning times), OUT/generated.csv (a row per
/// task) and OUT/tasks/<name>.json (each generated task, to re-run one alone). Prints the
/// per-family table. Returns the command's exit status (0 when the suite ran, whatever its
/// outcomes; 2 on bad input or an unwritable folder).
int RunGeneratedSuite(const GeneratedSuiteOptions& options);

}  // namespace uamp::cli
