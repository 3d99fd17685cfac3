#include "uamp/proto/benchmark_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "svg_text.h"

namespace uamp::proto {

using planner::BenchmarkConfiguration;
using planner::BenchmarkMetric;
using planner::BenchmarkNumbers;
using planner::BenchmarkResults;
using planner::BenchmarkRun;
using planner::BenchmarkStatistics;
using planner::BenchmarkStatus;
using planner::PairedRatio;
using Json = nlohmann::ordered_json;

namespace {

// A number for the log: shortest round-trip form; empty when not finite (OMPL: missing).
std::string Real(double value) {
  if (!std::isfinite(value)) return "";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.9g", value);
  return buffer;
}

// Log text must not break the format: no newlines, no "; " field separators.
std::string OneLine(std::string text) {
  for (char& c : text) {
    if (c == '\n' || c == '\r' || c == ';') c = ' ';
  }
  return text;
}

// Markdown text on one line, outside table syntax.
std::string MdText(std::string text) {
  for (char& c : text) {
    if (c == '\n' || c == '\r') c = ' ';
    if (c == '|') c = '/';
  }
  return text;
}

Json Number(double value) { return std::isfinite(value) ? Json(value) : Json(nullptr); }

constexpr double kNaNValue = std::numeric_limits<double>::quiet_NaN();

const char* kRunProperties[] = {
    "time REAL",
    "cpu time REAL",
    "memory REAL",
    "status ENUM",
    "solved BOOLEAN",
    "approximate solution BOOLEAN",
    "correct solution BOOLEAN",
    "valid segment fraction REAL",
    "solution length REAL",
    "solution smoothness REAL",
    "solution clearance REAL",
    "solution segments INTEGER",
    "optimized solution length REAL",
    "optimized solution smoothness REAL",
    "min clearance REAL",
    "mean clearance REAL",
    "min any pair clearance REAL",
    "max chain error REAL",
    "goal error REAL",
    "sampling time REAL",
    "optimization time REAL",
    "base path length REAL",
    "arm path length REAL",
    "trajectory duration REAL",
    "retries INTEGER",
    "optimized BOOLEAN",
    "plan status STRING",
};

std::string RunLine(const BenchmarkRun& run) {
  const BenchmarkNumbers& n = run.numbers;
  const bool crashed = n.status == BenchmarkStatus::kCrash;
  std::vector<std::string> fields = {
      Real(n.time_s),
      crashed ? "" : Real(n.cpu_time_s),
      n.memory_mb > 0.0 ? Real(n.memory_mb) : "",
      std::to_string(static_cast<int>(n.status)),
      n.solved ? "1" : "0",
      "0",
      n.solved ? "1" : "0",
      Real(n.valid_segment_fraction),
      Real(n.seed_length),
      Real(n.seed_smoothness),
      Real(n.mean_clearance_m),
      n.solved ? std::to_string(std::max(0, n.waypoints - 1)) : "",
      Real(n.length),
      Real(n.smoothness),
      Real(n.min_clearance_m),
      Real(n.mean_clearance_m),
      Real(n.min_any_clearance_m),
      Real(n.max_chain_error),
      Real(n.goal_error),
      crashed ? "" : Real(n.sampling_time_s),
      crashed ? "" : Real(n.optimization_time_s),
      Real(n.base_length_m),
      Real(n.arm_length_rad),
      Real(n.duration_s),
      crashed ? "" : std::to_string(n.retries),
      n.solved ? (n.optimized ? "1" : "0") : "",
      OneLine(run.plan_status),
  };
  std::string line;
  for (const std::string& f : fields) line += f + "; ";
  return line;
}

Json StatisticsJson(const BenchmarkStatistics& s) {
  Json j;
  j["runs"] = s.runs;
  j["solved"] = s.solved;
  j["crashed"] = s.crashed;
  j["success_rate"] = Number(s.success_rate);
  j["median_time_s"] = Number(s.median_time_s);
  j["p90_time_s"] = Number(s.p90_time_s);
  j["median_cpu_time_s"] = Number(s.median_cpu_time_s);
  j["p90_cpu_time_s"] = Number(s.p90_cpu_time_s);
  j["optimized"] = s.optimized;
  j["median_sampling_time_s"] = Number(s.median_sampling_time_s);
  j["median_optimization_time_s"] = Number(s.median_optimization_time_s);
  j["median_seed_length"] = Number(s.median_seed_length);
  j["median_length"] = Number(s.median_length);
  j["p90_length"] = Number(s.p90_length);
  j["median_smoothness"] = Number(s.median_smoothness);
  j["median_min_clearance_m"] = Number(s.median_min_clearance_m);
  j["median_mean_clearance_m"] = Number(s.median_mean_clearance_m);
  j["max_chain_error"] = Number(s.max_chain_error);
  j["max_goal_error"] = Number(s.max_goal_error);
  j["top_failure"] = s.top_failure;
  j["top_failure_count"] = s.top_failure_count;
  return j;
}

Json TaskStatisticsJson(const planner::TaskRunStatistics& s) {
  Json j;
  j["runs"] = s.runs;
  j["planned"] = s.planned;
  j["physically_succeeded"] = s.physically_succeeded;
  j["crashed"] = s.crashed;
  j["median_planning_time_s"] = Number(s.median_planning_time_s);
  j["median_path_length"] = Number(s.median_path_length);
  j["median_position_rmse_m"] = Number(s.median_position_rmse_m);
  j["median_attitude_rmse_rad"] = Number(s.median_attitude_rmse_rad);
  j["max_step_position_rmse_m"] = Number(s.max_step_position_rmse_m);
  j["max_step_attitude_rmse_rad"] = Number(s.max_step_attitude_rmse_rad);
  j["median_real_time_factor"] = Number(s.median_real_time_factor);
  j["top_failure"] = s.top_failure;
  j["top_failure_count"] = s.top_failure_count;
  return j;
}

std::vector<const planner::TaskRun*> TaskRuns(const BenchmarkResults& results, std::size_t t,
                                              std::size_t c) {
  std::vector<const planner::TaskRun*> runs;
  for (const planner::TaskRun& run : results.task_runs[t][c]) runs.push_back(&run);
  return runs;
}

// NLopt's answer against its own seed (the simplified OMPL path resampled to the optimiser's
// waypoints), per solved run of one problem and configuration: median ratios.
struct SeedRatios {
  int solved = 0;
  int kept = 0;
  double length = kNaNValue;
  double smoothness = kNaNValue;  ///< Over runs whose seed smoothness is > 1e-9.
  double optimization_time_s = kNaNValue;
};
SeedRatios SeedRatiosOf(const std::vector<BenchmarkRun>& runs) {
  SeedRatios r;
  std::vector<double> length, smoothness, time;
  for (const BenchmarkRun& run : runs) {
    const BenchmarkNumbers& n = run.numbers;
    if (!n.solved) continue;
    ++r.solved;
    if (n.optimized) ++r.kept;
    if (n.seed_length > 0.0) length.push_back(n.length / n.seed_length);
    if (n.seed_smoothness > 1e-9) smoothness.push_back(n.smoothness / n.seed_smoothness);
    time.push_back(n.optimization_time_s);
  }
  r.length = planner::Median(length);
  r.smoothness = planner::Median(smoothness);
  r.optimization_time_s = planner::Median(time);
  return r;
}

int FindConfiguration(const BenchmarkResults& results, const BenchmarkConfiguration& c) {
  for (std::size_t i = 0; i < results.configurations.size(); ++i) {
    if (results.configurations[i].Name() == c.Name()) return static_cast<int>(i);
  }
  return -1;
}

// Pairs of configurations differing in one factor: (a, b, label) with a/b reported.
struct Comparison {
  int a;
  int b;
  std::string label;
};

std::vector<Comparison> Comparisons(const BenchmarkResults& results, bool models) {
  std::vector<Comparison> out;
  for (std::size_t i = 0; i < results.configurations.size(); ++i) {
    BenchmarkConfiguration other = results.configurations[i];
    if (models) {
      if (other.model != "vkc") continue;
      other.model = "decoupled";
    } else {
      if (other.refinement != "nlopt") continue;
      other.refinement = "simplifier";
    }
    const int j = FindConfiguration(results, other);
    if (j < 0) continue;
    const BenchmarkConfiguration& c = results.configurations[i];
    out.push_back({static_cast<int>(i), j,
                   models ? c.sampler + " + " + c.refinement : c.model + " " + c.sampler});
  }
  return out;
}

struct RatioRow {
  std::string label;
  double success_a = 0.0;
  double success_b = 0.0;
  PairedRatio time, cpu_time, length, smoothness, clearance;
};

std::vector<RatioRow> Ratios(const BenchmarkResults& results, bool models) {
  std::vector<RatioRow> rows;
  for (const Comparison& c : Comparisons(results, models)) {
    const auto a = planner::ConfigurationRuns(results, c.a);
    const auto b = planner::ConfigurationRuns(results, c.b);
    RatioRow row;
    row.label = c.label;
    row.success_a = planner::Summarize(a).success_rate;
    row.success_b = planner::Summarize(b).success_rate;
    row.time = planner::PairedMedianRatio(a, b, BenchmarkMetric::kTime);
    row.cpu_time = planner::PairedMedianRatio(a, b, BenchmarkMetric::kCpuTime);
    row.length = planner::PairedMedianRatio(a, b, BenchmarkMetric::kLength);
    row.smoothness = planner::PairedMedianRatio(a, b, BenchmarkMetric::kSmoothness);
    row.clearance = planner::PairedMedianRatio(a, b, BenchmarkMetric::kMeanClearance);
    rows.push_back(row);
  }
  return rows;
}

Json RatioJson(const PairedRatio& r) {
  return Json{{"median", Number(r.median)}, {"pairs", r.pairs}};
}

std::string Fmt(double value, const char* format) {
  if (!std::isfinite(value)) return "–";
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, format, value);
  return buffer;
}

std::string Percent(double rate) { return Fmt(100.0 * rate, "%.0f %%"); }
std::string Ms(double s) { return Fmt(1000.0 * s, "%.0f"); }
std::string RatioText(const PairedRatio& r) {
  return r.pairs == 0 ? "– (0 pairs)" : Fmt(r.median, "%.2f") + " (" + std::to_string(r.pairs) + ")";
}

// --- SVG -----------------------------------------------------------------------------------------

struct Bar {
  std::string label;
  std::vector<double> values;  // one per series (NaN: none)
  double whisker = std::nan("");
};

std::string Escape(const std::string& text) { return detail::SvgEscape(text); }

std::string BarChart(const std::string& title, const std::string& unit,
                     const std::vector<std::string>& series, const std::vector<Bar>& bars) {
  static const char* kColors[] = {"#4878a8", "#e0a040", "#60a060", "#a05090"};
  const int label_width = 260;
  const int plot_width = 420;
  const int row = 10 + 12 * static_cast<int>(series.size());
  const int top = 48;
  const int height = top + row * static_cast<int>(bars.size()) + 40;
  double max_value = 0.0;
  for (const Bar& b : bars) {
    for (double v : b.values) {
      if (std::isfinite(v)) max_value = std::max(max_value, v);
    }
    if (std::isfinite(b.whisker)) max_value = std::max(max_value, b.whisker);
  }
  if (max_value <= 0.0) max_value = 1.0;
  const double scale = plot_width / max_value;
  std::ostringstream svg;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << label_width + plot_width + 90
      << "\" height=\"" << height << "\" font-family=\"sans-serif\" font-size=\"11\">\n";
  svg << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  svg << "<text x=\"10\" y=\"18\" font-size=\"14\">" << Escape(title) << "</text>\n";
  int legend_x = label_width;
  for (std::size_t s = 0; s < series.size(); ++s) {
    svg << "<rect x=\"" << legend_x << "\" y=\"26\" width=\"10\" height=\"10\" fill=\""
        << kColors[s % 4] << "\"/><text x=\"" << legend_x + 14 << "\" y=\"35\">"
        << Escape(series[s]) << "</text>\n";
    legend_x += 16 + 7 * static_cast<int>(series[s].size());
  }
  for (std::size_t i = 0; i < bars.size(); ++i) {
    const int y = top + static_cast<int>(i) * row;
    svg << "<text x=\"" << label_width - 6 << "\" y=\"" << y + row / 2 + 4
        << "\" text-anchor=\"end\">" << Escape(bars[i].label) << "</text>\n";
    for (std::size_t s = 0; s < bars[i].values.size(); ++s) {
      const double v = bars[i].values[s];
      const int by = y + 4 + 12 * static_cast<int>(s);
      if (!std::isfinite(v)) {
        svg << "<text x=\"" << label_width + 2 << "\" y=\"" << by + 9 << "\" fill=\"#999\">none</text>\n";
        continue;
      }
      svg << "<rect x=\"" << label_width << "\" y=\"" << by << "\" width=\"" << v * scale
          << "\" height=\"10\" fill=\"" << kColors[s % 4] << "\"/>\n";
      svg << "<text x=\"" << label_width + v * scale + 4 << "\" y=\"" << by + 9 << "\">"
          << Fmt(v, "%.3g") << "</text>\n";
    }
    if (std::isfinite(bars[i].whisker)) {
      const double x = label_width + bars[i].whisker * scale;
      svg << "<line x1=\"" << x << "\" y1=\"" << y + 2 << "\" x2=\"" << x << "\" y2=\"" << y + row - 2
          << "\" stroke=\"black\" stroke-width=\"2\"/>\n";
    }
  }
  const int axis_y = top + row * static_cast<int>(bars.size()) + 4;
  svg << "<line x1=\"" << label_width << "\" y1=\"" << axis_y << "\" x2=\""
      << label_width + plot_width << "\" y2=\"" << axis_y << "\" stroke=\"black\"/>\n";
  for (int k = 0; k <= 4; ++k) {
    const double v = max_value * k / 4.0;
    svg << "<text x=\"" << label_width + v * scale << "\" y=\"" << axis_y + 14
        << "\" text-anchor=\"middle\">" << Fmt(v, "%.3g") << "</text>\n";
  }
  svg << "<text x=\"" << label_width + plot_width / 2 << "\" y=\"" << axis_y + 30
      << "\" text-anchor=\"middle\">" << Escape(unit) << "</text>\n";
  svg << "</svg>\n";
  return svg.str();
}

}  // namespace

std::string BenchmarkLogFileName(const planner::BenchmarkProblem& problem) {
  std::string name = problem.name;
  for (char& c : name) {
    const bool keep = std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
    if (!keep) c = '_';
  }
  return name + ".log";
}

std::string OmplBenchmarkLog(const BenchmarkResults& results, int p) {
  const planner::BenchmarkProblem& problem = results.problems.at(p);
  std::ostringstream log;
  // Debian's OMPL writes an empty version; the parser then records "OMPL 0.0.0".
  log << "OMPL version 1.5.2\n";
  log << "Experiment " << problem.name << "\n";
  log << "5 experiment properties\n";
  log << "family STRING = " << problem.family << "\n";
  log << "step INTEGER = " << problem.step << "\n";
  log << "task STRING = " << OneLine(problem.task.name) << "\n";
  log << "suite STRING = " << results.suite << "\n";
  log << "sampling time budget REAL = " << Real(results.sampling_time_s) << "\n";
  log << "Running on " << (results.host.empty() ? "unknown" : results.host) << "\n";
  log << "Starting at " << results.date << "\n";
  log << "<<<|\n" << OneLine(problem.description) << "\n" << results.command << "\n|>>>\n";
  log << "<<<|\n" << results.cpu << "\n|>>>\n";
  log << results.seed << " is the random seed\n";
  // Per run: the step's segments each get the sampling budget and up to 4 attempts.
  log << Real(results.sampling_time_s) << " seconds per run\n";
  log << "0 MB per run\n";
  log << results.runs_per_configuration << " runs per planner\n";
  log << Real(results.problem_time_s.at(p)) << " seconds spent to collect the data\n";
  log << "1 enum type\n";
  log << "status";
  for (int s = 0; s <= static_cast<int>(BenchmarkStatus::kCrash); ++s) {
    log << "|" << planner::BenchmarkStatusName(static_cast<BenchmarkStatus>(s));
  }
  log << "\n";
  log << results.configurations.size() << " planners\n";
  for (std::size_t c = 0; c < results.configurations.size(); ++c) {
    const BenchmarkConfiguration& config = results.configurations[c];
    log << config.Name() << "\n";
    log << "4 common properties\n";
    log << "sampler STRING = " << config.sampler << "\n";
    log << "refinement STRING = " << config.refinement << "\n";
    log << "model STRING = " << config.model << "\n";
    log << "optimizer STRING = " << (config.refinement == "nlopt" ? "SLSQP" : "none") << "\n";
    log << std::size(kRunProperties) << " properties for each run\n";
    for (const char* property : kRunProperties) log << property << "\n";
    const std::vector<BenchmarkRun>& runs = results.runs.at(p).at(c);
    log << runs.size() << " runs\n";
    for (const BenchmarkRun& run : runs) log << RunLine(run) << "\n";
    log << ".\n";
  }
  return log.str();
}

std::string BenchmarkSummaryJson(const BenchmarkResults& results) {
  Json j;
  j["format"] = kBenchmarkSummaryFormat;
  j["suite"] = results.suite;
  j["seed"] = results.seed;
  j["runs_per_configuration"] = results.runs_per_configuration;
  j["sampling_time_budget_s"] = results.sampling_time_s;
  j["command"] = results.command;
  j["host"] = results.host;
  j["cpu"] = results.cpu;
  j["date"] = results.date;
  j["total_time_s"] = results.total_time_s;
  j["notes"] = results.notes;
  Json configurations = Json::array();
  for (std::size_t c = 0; c < results.configurations.size(); ++c) {
    const BenchmarkConfiguration& config = results.configurations[c];
    Json entry;
    entry["name"] = config.Name();
    entry["sampler"] = config.sampler;
    entry["refinement"] = config.refinement;
    entry["model"] = config.model;
    entry["statistics"] =
        StatisticsJson(planner::Summarize(planner::ConfigurationRuns(results, static_cast<int>(c))));
    configurations.push_back(entry);
  }
  j["configurations"] = configurations;
  for (const bool models : {true, false}) {
    Json rows = Json::array();
    for (const RatioRow& r : Ratios(results, models)) {
      rows.push_back(Json{{"configuration", r.label},
                          {"success_rate", Json::array({Number(r.success_a), Number(r.success_b)})},
                          {"time", RatioJson(r.time)},
                          {"cpu_time", RatioJson(r.cpu_time)},
                          {"length", RatioJson(r.length)},
                          {"smoothness", RatioJson(r.smoothness)},
                          {"mean_clearance", RatioJson(r.clearance)}});
    }
    j[models ? "vkc_vs_decoupled" : "nlopt_vs_simplifier"] = rows;
  }
  Json problems = Json::array();
  for (std::size_t p = 0; p < results.problems.size(); ++p) {
    const planner::BenchmarkProblem& problem = results.problems[p];
    Json entry;
    entry["name"] = problem.name;
    entry["family"] = problem.family;
    entry["task"] = problem.task.name;
    entry["step"] = problem.step;
    entry["description"] = problem.description;
    entry["log"] = BenchmarkLogFileName(problem);
    Json per = Json::object();
    for (std::size_t c = 0; c < results.configurations.size(); ++c) {
      std::vector<const BenchmarkRun*> runs;
      for (const BenchmarkRun& run : results.runs[p][c]) runs.push_back(&run);
      per[results.configurations[c].Name()] = StatisticsJson(planner::Summarize(runs));
    }
    entry["configurations"] = per;
    problems.push_back(entry);
  }
  j["problems"] = problems;
  Json whole = Json::array();
  for (std::size_t t = 0; t < results.task_names.size(); ++t) {
    for (std::size_t c = 0; c < results.task_configurations.size(); ++c) {
      Json runs = Json::array();
      for (const planner::TaskRun& run : results.task_runs[t][c]) {
        const planner::TaskRunNumbers& n = run.numbers;
        runs.push_back(Json{{"status", run.status},
                            {"message", run.message},
                            {"planned", n.planned},
                            {"physical_success", n.physical_success},
                            {"steps", n.steps},
                            {"steps_succeeded", n.steps_succeeded},
                            {"planning_time_s", Number(n.planning_time_s)},
                            {"cpu_time_s", Number(n.cpu_time_s)},
                            {"path_length", Number(n.path_length)},
                            {"position_rmse_m", Number(n.position_rmse_m)},
                            {"attitude_rmse_rad", Number(n.attitude_rmse_rad)},
                            {"worst_step_position_rmse_m", Number(n.worst_step_position_rmse_m)},
                            {"worst_step_attitude_rmse_rad", Number(n.worst_step_attitude_rmse_rad)},
                            {"real_time_factor", Number(n.real_time_factor)},
                            {"memory_mb", Number(n.memory_mb)}});
      }
      whole.push_back(Json{{"task", results.task_names[t]},
                           {"configuration", results.task_configurations[c].Name()},
                           {"statistics", TaskStatisticsJson(planner::SummarizeTaskRuns(
                                              TaskRuns(results, t, c)))},
                           {"runs", runs}});
    }
  }
  j["whole_tasks"] = whole;
  return j.dump(1) + "\n";
}

std::string BenchmarkSummaryMarkdown(const BenchmarkResults& results) {
  std::ostringstream md;
  md << "# `uamp bench` — suite " << results.suite << "\n\n";
  md << "- command: `" << results.command << "`\n";
  md << "- host: " << results.host << " (" << results.cpu << "), started " << results.date
     << " UTC, " << Fmt(results.total_time_s, "%.0f") << " s in all\n";
  md << "- " << results.problems.size() << " problems × " << results.configurations.size()
     << " configurations × " << results.runs_per_configuration << " runs, seed " << results.seed
     << ", OMPL budget " << Fmt(results.sampling_time_s, "%.2f")
     << " s per sampled segment (up to 4 attempts per segment)\n\n";
  md << "Times are per step, over every run (failures included): wall-clock (inflated when the "
        "machine is shared) and CPU time of the run's process; \"NLopt kept\": solved runs whose "
        "optimised trajectory passed the re-check (otherwise the resampled seed is returned). "
        "Lengths (VKC "
        "configuration space, mixed m and rad), smoothness (Σ‖Δ²x‖²) and clearances over solved "
        "runs only; clearances to the scene (self pairs excluded), capped at 2 m. \"seed length\": after OMPL's simplifier, before optimisation.\n\n";
  md << "## Per configuration\n\n";
  md << "| configuration | success | median / p90 time [ms] | median / p90 CPU [ms] | sampling / "
        "optimisation [ms] | NLopt kept | seed length | length | smoothness | min / mean clearance "
        "[mm] | max chain error | max goal error |\n";
  md << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  std::vector<BenchmarkStatistics> stats;
  for (std::size_t c = 0; c < results.configurations.size(); ++c) {
    const BenchmarkStatistics s =
        planner::Summarize(planner::ConfigurationRuns(results, static_cast<int>(c)));
    stats.push_back(s);
    md << "| " << results.configurations[c].Name() << " | " << Percent(s.success_rate) << " ("
       << s.solved << "/" << s.runs << (s.crashed ? ", " + std::to_string(s.crashed) + " crashed" : "")
       << ") | " << Ms(s.median_time_s) << " / " << Ms(s.p90_time_s) << " | "
       << Ms(s.median_cpu_time_s) << " / " << Ms(s.p90_cpu_time_s) << " | "
       << Ms(s.median_sampling_time_s) << " / " << Ms(s.median_optimization_time_s) << " | "
       << (results.configurations[c].refinement == "nlopt"
               ? std::to_string(s.optimized) + "/" + std::to_string(s.solved)
               : std::string("–"))
       << " | "
       << Fmt(s.median_seed_length, "%.2f") << " | " << Fmt(s.median_length, "%.2f") << " | "
       << Fmt(s.median_smoothness, "%.3g") << " | " << Fmt(1000 * s.median_min_clearance_m, "%.1f")
       << " / " << Fmt(1000 * s.median_mean_clearance_m, "%.0f") << " | "
       << Fmt(s.max_chain_error, "%.1e") << " | " << Fmt(s.max_goal_error, "%.1e") << " |\n";
  }
  for (const bool models : {true, false}) {
    md << "\n## " << (models ? "VKC vs decoupled" : "NLopt vs simplifier")
       << " (paired median ratios a/b over runs both solved; pairs in parentheses)\n\n";
    md << "| configuration | success a / b | time | CPU time | length | smoothness | mean clearance "
          "|\n";
    md << "|---|---|---|---|---|---|---|\n";
    for (const RatioRow& r : Ratios(results, models)) {
      md << "| " << r.label << " | " << Percent(r.success_a) << " / " << Percent(r.success_b)
         << " | " << RatioText(r.time) << " | " << RatioText(r.cpu_time) << " | "
         << RatioText(r.length) << " | "
         << RatioText(r.smoothness) << " | " << RatioText(r.clearance) << " |\n";
    }
  }
  bool any_nlopt = false;
  for (const BenchmarkConfiguration& c : results.configurations) any_nlopt |= c.refinement == "nlopt";
  if (any_nlopt) {
    md << "\n## NLopt against its own seed, per problem\n\n"
          "Median over solved runs of the returned path's length and smoothness divided by those "
          "of its seed: the simplified OMPL path of the same run resampled to the optimiser's "
          "waypoints (1.00 when the re-check rejected NLopt's answer and the seed was returned, "
          "or when the seed is already a straight line). Smoothness ratios only over seeds with "
          "Σ‖Δ²x‖² > 1e-9 (a straight seed has none to remove). Optimisation time: median wall "
          "time of the optimisation stage.\n\n";
    md << "| problem | configuration | NLopt kept | length ratio | smoothness ratio | "
          "optimisation [ms] |\n|---|---|---|---|---|---|\n";
    for (std::size_t p = 0; p < results.problems.size(); ++p) {
      for (std::size_t c = 0; c < results.configurations.size(); ++c) {
        if (results.configurations[c].refinement != "nlopt") continue;
        const SeedRatios r = SeedRatiosOf(results.runs[p][c]);
        md << "| " << results.problems[p].name << " | " << results.configurations[c].Name() << " | "
           << r.kept << "/" << r.solved << " | " << Fmt(r.length, "%.2f") << " | "
           << Fmt(r.smoothness, "%.2f") << " | " << Ms(r.optimization_time_s) << " |\n";
      }
    }
  }
  if (!results.task_names.empty()) {
    md << "\n## Whole tasks in closed loop\n\n"
          "Each bundled task planned from start to end with the configuration (and the task's own "
          "sampling budget, as `uamp plan` runs it), then flown in the "
          "closed-loop ODE simulation (noise and the 20 ms delay as the task sets them, the "
          "simulation seeded with the run's seed). Physical success: every step's check held. "
          "Tracking RMSE of the true state against the reference over the whole flight (median "
          "over simulated runs), and of the worst step of any run.\n\n";
    md << "| task | configuration | planned | physical success | median planning [ms] | median "
          "length | position RMSE median / worst step [mm] | attitude RMSE median / worst step "
          "[°] | real-time factor |\n|---|---|---|---|---|---|---|---|---|\n";
    constexpr double kDeg = 180.0 / 3.14159265358979323846;
    for (std::size_t t = 0; t < results.task_names.size(); ++t) {
      for (std::size_t c = 0; c < results.task_configurations.size(); ++c) {
        const planner::TaskRunStatistics s = planner::SummarizeTaskRuns(TaskRuns(results, t, c));
        md << "| " << results.task_names[t] << " | " << results.task_configurations[c].Name()
           << " | " << s.planned << "/" << s.runs
           << (s.crashed ? " (" + std::to_string(s.crashed) + " crashed)" : "") << " | "
           << s.physically_succeeded << "/" << s.runs << " | " << Ms(s.median_planning_time_s)
           << " | " << Fmt(s.median_path_length, "%.2f") << " | "
           << Fmt(1000 * s.median_position_rmse_m, "%.1f") << " / "
           << Fmt(1000 * s.max_step_position_rmse_m, "%.1f") << " | "
           << Fmt(kDeg * s.median_attitude_rmse_rad, "%.2f") << " / "
           << Fmt(kDeg * s.max_step_attitude_rmse_rad, "%.2f") << " | "
           << Fmt(s.median_real_time_factor, "%.0f") << "× |\n";
      }
    }
    md << "\nMost frequent failure per task and configuration:\n\n";
    bool any_failure = false;
    for (std::size_t t = 0; t < results.task_names.size(); ++t) {
      for (std::size_t c = 0; c < results.task_configurations.size(); ++c) {
        const planner::TaskRunStatistics s = planner::SummarizeTaskRuns(TaskRuns(results, t, c));
        if (s.top_failure_count == 0) continue;
        any_failure = true;
        md << "- " << results.task_names[t] << ", " << results.task_configurations[c].Name() << " ("
           << s.top_failure_count << "×): " << MdText(s.top_failure) << "\n";
      }
    }
    if (!any_failure) md << "- none\n";
  }
  md << "\n## Per problem (success, median time [ms])\n\n| problem |";
  for (const BenchmarkConfiguration& c : results.configurations) md << " " << c.Name() << " |";
  md << "\n|---|";
  for (std::size_t c = 0; c < results.configurations.size(); ++c) md << "---|";
  md << "\n";
  for (std::size_t p = 0; p < results.problems.size(); ++p) {
    md << "| " << results.problems[p].name << " |";
    for (std::size_t c = 0; c < results.configurations.size(); ++c) {
      std::vector<const BenchmarkRun*> runs;
      for (const BenchmarkRun& run : results.runs[p][c]) runs.push_back(&run);
      const BenchmarkStatistics s = planner::Summarize(runs);
      md << " " << Percent(s.success_rate) << ", " << Ms(s.median_time_s) << " |";
    }
    md << "\n";
  }
  md << "\n## Most frequent failure per configuration\n\n";
  for (std::size_t c = 0; c < results.configurations.size(); ++c) {
    if (stats[c].top_failure_count == 0) continue;
    md << "- " << results.configurations[c].Name() << " (" << stats[c].top_failure_count << "×): "
       << MdText(stats[c].top_failure) << "\n";
  }
  if (!results.notes.empty()) {
    md << "\n## Notes\n\n";
    for (const std::string& note : results.notes) md << "- " << MdText(note) << "\n";
  }
  md << "\n## Problems\n\n";
  for (const planner::BenchmarkProblem& problem : results.problems) {
    md << "- " << problem.name << " (" << problem.family << "): " << MdText(problem.description)
       << "\n";
  }
  return md.str();
}

std::vector<std::pair<std::string, std::string>> BenchmarkPlots(const BenchmarkResults& results) {
  std::vector<Bar> success, time, length, smoothness, clearance;
  for (std::size_t c = 0; c < results.configurations.size(); ++c) {
    const std::string name = results.configurations[c].Name();
    const BenchmarkStatistics s =
        planner::Summarize(planner::ConfigurationRuns(results, static_cast<int>(c)));
    success.push_back({name, {100.0 * s.success_rate}});
    time.push_back({name,
                    {s.median_sampling_time_s, s.median_optimization_time_s, s.median_time_s,
                     s.median_cpu_time_s},
                    s.p90_time_s});
    length.push_back({name, {s.median_seed_length, s.median_length}});
    smoothness.push_back({name, {s.median_smoothness}});
    clearance.push_back({name, {1000.0 * s.median_min_clearance_m, 1000.0 * s.median_mean_clearance_m}});
  }
  const std::string suffix = " (suite " + results.suite + ", " +
                             std::to_string(results.runs_per_configuration) + " runs)";
  return {
      {"success_rate.svg", BarChart("Success rate" + suffix, "%", {"solved"}, success)},
      {"time.svg", BarChart("Planning time per step: medians, p90 as a bar" + suffix, "s",
                            {"sampling", "optimisation", "total", "CPU"}, time)},
      {"length.svg", BarChart("Median path length" + suffix, "VKC configuration space",
                              {"after simplifier", "returned"}, length)},
      {"smoothness.svg", BarChart("Median smoothness Σ‖Δ²x‖²" + suffix, "", {"returned"}, smoothness)},
      {"clearance.svg", BarChart("Median clearance" + suffix, "mm", {"min", "mean"}, clearance)},
  };
}

}  // namespace uamp::proto
