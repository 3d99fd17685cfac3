// The report page in headless Chromium (Debian's package), opened from a file:// URL with the
// network off, driven over the DevTools protocol by browser_check.py: no console errors, nothing
// fetched, the 3-D view and every plot drawn (pixels of a screenshot, not the DOM), and dragging
// the scrubber changes the 3-D view.

#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "report_fixture.h"
#include "sim_fixture.h"
#include "uamp/report/report.h"

namespace uamp::report {
namespace {

std::string Run(const std::string& command) {
  std::string out;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return out;
  std::array<char, 4096> buffer{};
  while (std::fgets(buffer.data(), buffer.size(), pipe)) out += buffer.data();
  pclose(pipe);
  return out;
}

nlohmann::json CheckInBrowser(const std::string& page, const std::string& name) {
  // One folder per process: several builds of the project may run their tests at once.
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("uamp_report_test_" + name + "_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::filesystem::path file = dir / "report.html";
  std::ofstream(file, std::ios::binary) << page;
  const std::string out =
      Run(std::string(UAMP_PYTHON) + " " + UAMP_BROWSER_CHECK + " --chromium " + UAMP_CHROMIUM +
          " --screenshot " + (dir / "screenshot.png").string() + " " + file.string());
  try {
    return nlohmann::json::parse(out);
  } catch (const std::exception& e) {
    return nlohmann::json{{"failure", std::string("browser_check.py printed no JSON: ") + out}};
  }
}

class BrowserTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (std::string(UAMP_CHROMIUM).empty() ||
        std::string(UAMP_CHROMIUM).find("NOTFOUND") != std::string::npos) {
      GTEST_SKIP() << "chromium is not installed";
    }
    ASSERT_EQ(test::PlannedCabinet().plan.status, planner::PlanStatus::kSuccess);
  }

  static void ExpectWorkingPage(const nlohmann::json& r, std::size_t expected_plots) {
    ASSERT_FALSE(r.contains("failure")) << r.dump(1);
    EXPECT_TRUE(r["console_errors"].empty()) << r["console_errors"].dump(1);
    EXPECT_TRUE(r["requests"].empty()) << r["requests"].dump(1);
    ASSERT_TRUE(r["webgl"].get<bool>()) << "no WebGL context";
    ASSERT_TRUE(r["ready_ms"].is_number()) << r.dump(1);
    const auto& regions = r["regions"];
    ASSERT_TRUE(regions.contains("view"));
    // The scene (floor, cabinet, table, vehicle) covers a good part of the view.
    EXPECT_GT(regions["view"]["drawn"].get<double>(), 0.10) << regions["view"].dump();
    std::size_t plots = 0;
    for (const auto& [name, region] : regions.items()) {
      if (name == "view") continue;
      ++plots;
      // Curves are drawn in saturated colours; grid, axes and text are grey.
      EXPECT_GT(region["coloured"].get<double>(), 0.003) << name << ": " << region.dump();
    }
    EXPECT_EQ(plots, expected_plots) << regions.dump(1);
    const auto& scrub = r["scrub"];
    ASSERT_TRUE(scrub.contains("changed")) << r.dump(1);
    EXPECT_LT(scrub["time_a"].get<double>(), scrub["time_b"].get<double>()) << scrub.dump();
    EXPECT_GT(scrub["changed"].get<double>(), 0.01)
        << "scrubbing did not change the 3-D view: " << scrub.dump();
    std::cout << "ready after " << r["ready_ms"] << " ms (page), " << r["wall_ready_ms"]
              << " ms (wall); view " << regions["view"]["drawn"] << " drawn; scrub changed "
              << scrub["changed"] << " of the view\n";
  }
};

TEST_F(BrowserTest, PlannedOnlyPageWorksOffline) {
  const auto& p = test::PlannedCabinet();
  const nlohmann::json r = CheckInBrowser(RenderReport(p.task, p.plan, nullptr), "planned");
  // Planned position, attitude, arm joints, object joints.
  ExpectWorkingPage(r, 4);
  EXPECT_FALSE(r["layout"]["simulation"].get<bool>());
  EXPECT_NE(r["notice"].get<std::string>().find("No simulation result"), std::string::npos)
      << r["notice"];
}

TEST_F(BrowserTest, SimulatedPageWorksOffline) {
  const auto& p = test::PlannedCabinet();
  const sim::SimulationResult simulation = test::SyntheticSimulation(p.task, p.plan);
  const nlohmann::json r = CheckInBrowser(RenderReport(p.task, p.plan, &simulation), "simulated");
  // Position, attitude, tracking error, T, α, β, arm joints, object joints.
  ExpectWorkingPage(r, 8);
  EXPECT_TRUE(r["layout"]["simulation"].get<bool>());
  EXPECT_EQ(r["notice"].get<std::string>(), "");
}

// An execution's page: its replans are markers of their own on the timeline (uamp execute).
TEST_F(BrowserTest, ReplanMarkersOnTheTimeline) {
  const auto& p = test::PlannedCabinet();
  const sim::SimulationResult simulation = test::SyntheticSimulation(p.task, p.plan);
  ReportOptions options;
  options.events = {{5.0, "R1", "replan 1 (step_failed at step 3): success", true},
                    {12.0, "R2", "replan 2 (step_failed at step 5): infeasible", false},
                    {1e6, "R3", "after the end: not drawn", true}};
  const nlohmann::json r = CheckInBrowser(RenderReport(p.task, p.plan, &simulation, options), "replans");
  ExpectWorkingPage(r, 8);
  EXPECT_EQ(r["layout"]["events"], 2) << r["layout"].dump();
}

}  // namespace
}  // namespace uamp::report
