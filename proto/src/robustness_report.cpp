// robustness.json, robustness.md and the SVG plots of a Monte-Carlo run (robustness.h).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "robustness_json.h"
#include "svg_text.h"
#include "uamp/proto/robustness.h"

namespace uamp::proto {

using detail::Json;

namespace {

Json Number(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

struct Spread {
  double p50 = 0.0, p95 = 0.0, max = 0.0;
};

Spread SpreadOf(const std::vector<double>& values) {
  return {Percentile(values, 50.0), Percentile(values, 95.0), Percentile(values, 100.0)};
}

Json SpreadJson(const Spread& s) {
  return Json{{"p50", Number(s.p50)}, {"p95", Number(s.p95)}, {"max", Number(s.max)}};
}

// The error quantities the summary reports: (name, member of TrialErrors).
struct Quantity {
  const char* name;
  double TrialErrors::*member;
};
constexpr Quantity kQuantities[] = {{"position_max_m", &TrialErrors::position_max_m},
                                    {"position_rmse_m", &TrialErrors::position_rmse_m},
                                    {"attitude_max_rad", &TrialErrors::attitude_max_rad},
                                    {"attitude_rmse_rad", &TrialErrors::attitude_rmse_rad},
                                    {"ee_max_m", &TrialErrors::ee_max_m},
                                    {"ee_rmse_m", &TrialErrors::ee_rmse_m}};

// The numbers of the summary, computed once for the JSON, the Markdown and the plots.
struct Summary {
  int trials = 0, successes = 0;
  std::pair<double, double> wilson;
  std::map<std::string, Spread> errors;  // by quantity name
  struct Step {
    std::string action;
    int trials = 0, successes = 0;
    std::pair<double, double> wilson;
    std::map<std::string, Spread> errors;
  };
  std::vector<Step> steps;
  struct Failure {
    std::string category;
    int count = 0;
    std::map<int, int> steps;  // failed step → count
  };
  std::vector<Failure> failures;  // most frequent first, then by name
  std::vector<const TrialOutcome*> worst;
};

Summary Summarise(const RobustnessRun& run, const std::vector<TrialOutcome>& outcomes) {
  Summary s;
  s.trials = static_cast<int>(outcomes.size());
  for (const TrialOutcome& t : outcomes) s.successes += t.success() ? 1 : 0;
  s.wilson = WilsonInterval95(s.successes, s.trials);
  for (const Quantity& q : kQuantities) {
    std::vector<double> values;
    for (const TrialOutcome& t : outcomes) {
      if (t.status != "crashed") values.push_back(t.errors.*q.member);
    }
    s.errors[q.name] = SpreadOf(values);
  }
  for (std::size_t i = 0; i < run.step_actions.size(); ++i) {
    Summary::Step step;
    step.action = run.step_actions[i];
    std::map<std::string, std::vector<double>> values;
    for (const TrialOutcome& t : outcomes) {
      // A trial whose simulation stopped before this step (divergence, a crash) counts as a failure
      // of the step it did not reach.
      ++step.trials;
      if (i < t.steps.size()) {
        step.successes += t.steps[i].success ? 1 : 0;
        for (const Quantity& q : kQuantities) values[q.name].push_back(t.steps[i].errors.*q.member);
      }
    }
    step.wilson = WilsonInterval95(step.successes, step.trials);
    for (const Quantity& q : kQuantities) step.errors[q.name] = SpreadOf(values[q.name]);
    s.steps.push_back(std::move(step));
  }
  std::map<std::string, Summary::Failure> failures;
  for (const TrialOutcome& t : outcomes) {
    if (t.failure.empty()) continue;
    Summary::Failure& f = failures[t.failure];
    f.category = t.failure;
    ++f.count;
    if (t.failed_step >= 0) ++f.steps[t.failed_step];
  }
  for (auto& [name, f] : failures) s.failures.push_back(std::move(f));
  std::stable_sort(
      s.failures.begin(), s.failures.end(),
      [](const Summary::Failure& a, const Summary::Failure& b) { return a.count > b.count; });
  // The worst trials: failures first, then by the largest position error (NaN last), then by index.
  for (const TrialOutcome& t : outcomes) s.worst.push_back(&t);
  auto badness = [](const TrialOutcome* t) {
    return std::isfinite(t->errors.position_max_m) ? t->errors.position_max_m : -1.0;
  };
  std::stable_sort(s.worst.begin(), s.worst.end(),
                   [&](const TrialOutcome* a, const TrialOutcome* b) {
                     if (a->success() != b->success()) return !a->success();
                     return badness(a) > badness(b);
                   });
  if (s.worst.size() > static_cast<std::size_t>(kWorstTrials)) s.worst.resize(kWorstTrials);
  return s;
}

Json RateJson(int successes, int trials, const std::pair<double, double>& wilson) {
  return Json{{"successes", successes},
              {"trials", trials},
              {"rate", trials > 0 ? Json(static_cast<double>(successes) / trials) : Json(nullptr)},
              {"wilson95", Json::array({wilson.first, wilson.second})}};
}

Json ErrorsJson(const std::map<std::string, Spread>& errors) {
  Json j = Json::object();
  for (const Quantity& q : kQuantities) j[q.name] = SpreadJson(errors.at(q.name));
  return j;
}

std::string Fmt(double v, const char* format) {
  if (!std::isfinite(v)) return "–";
  char text[64];
  std::snprintf(text, sizeof(text), format, v);
  return text;
}

std::string Command(const RobustnessRun& run, int trial) {
  return run.rerun_command.empty() ? "" : run.rerun_command + std::to_string(trial);
}

}  // namespace

std::string RobustnessToJson(const RobustnessRun& run, const std::vector<TrialOutcome>& outcomes) {
  const Summary s = Summarise(run, outcomes);
  Json j;
  j["format"] = kRobustnessFormat;
  j["task"] = run.task_name;
  j["seed"] = run.seed;
  j["trials"] = run.trials;
  Json parameters = Json::array();
  for (const RobustnessParameter& p : run.params.parameters) {
    parameters.push_back(
        Json{{"pointer", p.pointer}, {"distribution", Json::parse(p.distribution.json)}});
  }
  j["parameters"] = std::move(parameters);
  j["plan"] = Json{{"status", run.plan_status}, {"steps", run.step_actions}};
  j["success"] = RateJson(s.successes, s.trials, s.wilson);
  j["errors"] = ErrorsJson(s.errors);
  Json steps = Json::array();
  for (std::size_t i = 0; i < s.steps.size(); ++i) {
    const Summary::Step& step = s.steps[i];
    Json entry{{"index", i}, {"action", step.action}};
    entry.update(RateJson(step.successes, step.trials, step.wilson));
    entry["errors"] = ErrorsJson(step.errors);
    steps.push_back(std::move(entry));
  }
  j["steps"] = std::move(steps);
  Json failures = Json::array();
  for (const Summary::Failure& f : s.failures) {
    Json by_step = Json::object();
    for (const auto& [step, count] : f.steps) by_step[std::to_string(step)] = count;
    failures.push_back(
        Json{{"category", f.category}, {"count", f.count}, {"steps", std::move(by_step)}});
  }
  j["failures"] = std::move(failures);
  Json worst = Json::array();
  for (const TrialOutcome* t : s.worst) {
    worst.push_back(Json{{"trial", t->trial},
                         {"seed", t->seed},
                         {"status", t->status},
                         {"failure", t->failure.empty() ? Json(nullptr) : Json(t->failure)},
                         {"position_max_m", Number(t->errors.position_max_m)},
                         {"command", Command(run, t->trial)}});
  }
  j["worst"] = std::move(worst);
  if (run.include_timing) j["timing"] = Json{{"wall_s", Number(run.wall_s)}, {"jobs", run.jobs}};
  Json trials = Json::array();
  for (const TrialOutcome& t : outcomes) trials.push_back(detail::TrialJson(t));
  j["trial_outcomes"] = std::move(trials);
  return j.dump(run.indent) + "\n";
}

std::string RobustnessMarkdown(const RobustnessRun& run,
                               const std::vector<TrialOutcome>& outcomes) {
  const Summary s = Summarise(run, outcomes);
  constexpr double kDeg = 180.0 / M_PI;
  std::ostringstream md;
  md << "# Robustness of the plan of `" << run.task_name << "`\n\n";
  md << run.trials << " trials, seed " << run.seed << ", plan " << run.plan_status;
  if (run.include_timing)
    md << ", " << Fmt(run.wall_s, "%.1f") << " s wall with " << run.jobs << " process(es)";
  md << ".\n\n";
  md << "Parameters (the trial's simulation seed is derived from the run's seed unless one is "
        "given):\n\n";
  if (run.params.parameters.empty()) md << "- none: only `/simulation/seed` varies\n";
  for (const RobustnessParameter& p : run.params.parameters) {
    md << "- `" << p.pointer << "`: `" << p.distribution.json << "`\n";
  }
  md << "\n**Success: " << s.successes << " / " << s.trials << " = "
     << Fmt(s.trials > 0 ? 100.0 * s.successes / s.trials : NAN, "%.1f")
     << " %** (Wilson 95 %: " << Fmt(100.0 * s.wilson.first, "%.1f") << " – "
     << Fmt(100.0 * s.wilson.second, "%.1f") << " %)\n\n";
  md << "| step | action | success | Wilson 95 % | position max p50 / p95 / max [mm] | attitude "
        "max p50 / "
        "p95 / max [°] | end effector max p50 / p95 / max [mm] |\n|---|---|---|---|---|---|---|\n";
  auto spread = [](const Spread& x, double scale) {
    return Fmt(scale * x.p50, "%.2f") + " / " + Fmt(scale * x.p95, "%.2f") + " / " +
           Fmt(scale * x.max, "%.2f");
  };
  for (std::size_t i = 0; i < s.steps.size(); ++i) {
    const Summary::Step& step = s.steps[i];
    md << "| " << i << " | " << step.action << " | " << step.successes << " / " << step.trials
       << " | " << Fmt(100.0 * step.wilson.first, "%.1f") << " – "
       << Fmt(100.0 * step.wilson.second, "%.1f") << " % | "
       << spread(step.errors.at("position_max_m"), 1000.0) << " | "
       << spread(step.errors.at("attitude_max_rad"), kDeg) << " | "
       << spread(step.errors.at("ee_max_m"), 1000.0) << " |\n";
  }
  md << "| all | | " << s.successes << " / " << s.trials << " | "
     << Fmt(100.0 * s.wilson.first, "%.1f") << " – " << Fmt(100.0 * s.wilson.second, "%.1f")
     << " % | " << spread(s.errors.at("position_max_m"), 1000.0) << " | "
     << spread(s.errors.at("attitude_max_rad"), kDeg) << " | "
     << spread(s.errors.at("ee_max_m"), 1000.0) << " |\n\n";
  md << "RMS over the run, p50 / p95 / max: position "
     << spread(s.errors.at("position_rmse_m"), 1000.0) << " mm, attitude "
     << spread(s.errors.at("attitude_rmse_rad"), kDeg) << " °, end effector "
     << spread(s.errors.at("ee_rmse_m"), 1000.0) << " mm.\n\n";
  md << "## Failures\n\n";
  if (s.failures.empty()) md << "none\n";
  for (const Summary::Failure& f : s.failures) {
    md << "- `" << f.category << "`: " << f.count;
    if (!f.steps.empty()) {
      md << " (";
      bool first = true;
      for (const auto& [step, count] : f.steps) {
        md << (first ? "" : ", ") << "step " << step << ": " << count;
        first = false;
      }
      md << ")";
    }
    md << "\n";
  }
  md << "\n## Worst trials\n\n| trial | seed | status | position max [mm] | re-run "
        "|\n|---|---|---|---|---|\n";
  for (const TrialOutcome* t : s.worst) {
    const std::string command = Command(run, t->trial);
    md << "| " << t->trial << " | " << t->seed << " | " << t->status
       << (t->failure.empty() ? "" : " (" + t->failure + ")") << " | "
       << Fmt(1000.0 * t->errors.position_max_m, "%.2f") << " | "
       << (command.empty() ? "" : "`" + command + "`") << " |\n";
  }
  return md.str();
}

namespace {

// Success per step: a bar of the rate and a whisker over its Wilson interval.
std::string SuccessChart(const Summary& s) {
  const int label_width = 160, plot_width = 420, row = 22, top = 40;
  const int rows = static_cast<int>(s.steps.size()) + 1;
  const int height = top + row * rows + 40;
  std::ostringstream svg;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << label_width + plot_width + 90
      << "\" height=\"" << height << "\" font-family=\"sans-serif\" font-size=\"11\">\n";
  svg << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  svg << "<text x=\"10\" y=\"18\" font-size=\"14\">Success per step (bar) with the Wilson 95 % "
         "interval "
         "(whisker), "
      << s.trials << " trials</text>\n";
  auto bar = [&](int i, const std::string& label, int successes, int trials,
                 std::pair<double, double> w) {
    const int y = top + i * row;
    const double rate = trials > 0 ? static_cast<double>(successes) / trials : 0.0;
    svg << "<text x=\"" << label_width - 6 << "\" y=\"" << y + 14 << "\" text-anchor=\"end\">"
        << detail::SvgEscape(label) << "</text>\n";
    svg << "<rect x=\"" << label_width << "\" y=\"" << y + 4 << "\" width=\"" << rate * plot_width
        << "\" height=\"12\" fill=\"#4878a8\"/>\n";
    const int wy = y + 10;
    svg << "<line x1=\"" << label_width + w.first * plot_width << "\" y1=\"" << wy << "\" x2=\""
        << label_width + w.second * plot_width << "\" y2=\"" << wy
        << "\" stroke=\"black\" stroke-width=\"2\"/>\n";
    for (double e : {w.first, w.second}) {
      svg << "<line x1=\"" << label_width + e * plot_width << "\" y1=\"" << wy - 5 << "\" x2=\""
          << label_width + e * plot_width << "\" y2=\"" << wy + 5
          << "\" stroke=\"black\" stroke-width=\"2\"/>\n";
    }
    svg << "<text x=\"" << label_width + plot_width + 6 << "\" y=\"" << y + 14 << "\">"
        << Fmt(100.0 * rate, "%.1f") << " %</text>\n";
  };
  for (std::size_t i = 0; i < s.steps.size(); ++i) {
    bar(static_cast<int>(i), std::to_string(i) + " " + s.steps[i].action, s.steps[i].successes,
        s.steps[i].trials, s.steps[i].wilson);
  }
  bar(rows - 1, "whole task", s.successes, s.trials, s.wilson);
  const int axis_y = top + row * rows + 4;
  svg << "<line x1=\"" << label_width << "\" y1=\"" << axis_y << "\" x2=\""
      << label_width + plot_width << "\" y2=\"" << axis_y << "\" stroke=\"black\"/>\n";
  for (int k = 0; k <= 4; ++k) {
    svg << "<text x=\"" << label_width + plot_width * k / 4 << "\" y=\"" << axis_y + 14
        << "\" text-anchor=\"middle\">" << 25 * k << " %</text>\n";
  }
  svg << "</svg>\n";
  return svg.str();
}

// A histogram of `values` (finite ones) in 20 equal bins from 0 to the largest value.
std::string Histogram(const std::string& title, const std::string& unit,
                      std::vector<double> values) {
  std::erase_if(values, [](double v) { return !std::isfinite(v); });
  constexpr int kBins = 20;
  const int left = 50, plot_width = 500, plot_height = 200, top = 40;
  double max_value = 0.0;
  for (double v : values) max_value = std::max(max_value, v);
  if (max_value <= 0.0) max_value = 1.0;
  std::vector<int> counts(kBins, 0);
  for (double v : values) counts[std::min(kBins - 1, static_cast<int>(v / max_value * kBins))] += 1;
  const int max_count = std::max(1, *std::max_element(counts.begin(), counts.end()));
  std::ostringstream svg;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << left + plot_width + 30
      << "\" height=\"" << top + plot_height + 50
      << "\" font-family=\"sans-serif\" font-size=\"11\">\n";
  svg << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  svg << "<text x=\"10\" y=\"18\" font-size=\"14\">" << detail::SvgEscape(title) << " ("
      << values.size() << " trials)</text>\n";
  const double bin_width = static_cast<double>(plot_width) / kBins;
  for (int b = 0; b < kBins; ++b) {
    const double h = static_cast<double>(counts[b]) / max_count * plot_height;
    svg << "<rect x=\"" << left + b * bin_width << "\" y=\"" << top + plot_height - h
        << "\" width=\"" << bin_width - 1 << "\" height=\"" << h << "\" fill=\"#4878a8\"/>\n";
  }
  const int axis_y = top + plot_height;
  svg << "<line x1=\"" << left << "\" y1=\"" << axis_y << "\" x2=\"" << left + plot_width
      << "\" y2=\"" << axis_y << "\" stroke=\"black\"/>\n";
  svg << "<line x1=\"" << left << "\" y1=\"" << top << "\" x2=\"" << left << "\" y2=\"" << axis_y
      << "\" stroke=\"black\"/>\n";
  svg << "<text x=\"" << left - 4 << "\" y=\"" << top + 4 << "\" text-anchor=\"end\">" << max_count
      << "</text>\n";
  svg << "<text x=\"" << left - 4 << "\" y=\"" << axis_y << "\" text-anchor=\"end\">0</text>\n";
  for (int k = 0; k <= 4; ++k) {
    svg << "<text x=\"" << left + plot_width * k / 4 << "\" y=\"" << axis_y + 14
        << "\" text-anchor=\"middle\">" << Fmt(max_value * k / 4.0, "%.3g") << "</text>\n";
  }
  svg << "<text x=\"" << left + plot_width / 2 << "\" y=\"" << axis_y + 32
      << "\" text-anchor=\"middle\">" << detail::SvgEscape(unit) << "</text>\n";
  svg << "</svg>\n";
  return svg.str();
}

}  // namespace

std::vector<std::pair<std::string, std::string>> RobustnessPlots(
    const RobustnessRun& run, const std::vector<TrialOutcome>& outcomes) {
  const Summary s = Summarise(run, outcomes);
  constexpr double kDeg = 180.0 / M_PI;
  std::vector<double> position, attitude, ee;
  for (const TrialOutcome& t : outcomes) {
    if (t.status == "crashed") continue;
    position.push_back(1000.0 * t.errors.position_max_m);
    attitude.push_back(kDeg * t.errors.attitude_max_rad);
    ee.push_back(1000.0 * t.errors.ee_max_m);
  }
  return {
      {"success.svg", SuccessChart(s)},
      {"position_error.svg", Histogram("Largest position error of each trial", "mm", position)},
      {"attitude_error.svg", Histogram("Largest attitude error of each trial", "°", attitude)},
      {"ee_error.svg", Histogram("Largest end-effector position error of each trial", "mm", ee)}};
}

}  // namespace uamp::proto
