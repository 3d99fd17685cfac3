// The simulation result document: schema-valid, the time series under its contract column names, the
// CSV with the same header, non-finite numbers as null.

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "json_schema.h"
#include "test_util.h"
#include "uamp/proto/sim_json.h"

namespace uamp::proto {
namespace {

using Json = nlohmann::ordered_json;

const test::JsonSchema& Schema() {
  static const test::JsonSchema schema =
      test::JsonSchema::FromFile(test::SourceDir() + "/proto/schema/sim.schema.json");
  return schema;
}

sim::SimulationResult Example() {
  sim::SimulationResult r;
  r.status = sim::SimulationStatus::kStepFailed;
  r.message = "step 1 (move_joint) failed: cabinet/door_hinge = 1.5";
  r.failed_step = 1;
  r.seed = 3;
  r.delay_s = 0.02;
  r.physics_step_s = 0.001;
  r.simulated_time_s = 0.02;
  r.wall_time_s = 0.001;
  r.real_time_factor = 20.0;
  for (int k = 0; k < 2; ++k) {
    sim::StepSimulation s;
    s.index = k;
    s.action = k == 0 ? "pick" : "move_joint";
    s.success = k == 0;
    s.tracking.position_rmse_m = 0.004;
    s.tracking.samples = 2;
    if (k == 1) {
      s.checked = "cabinet/door_hinge";
      s.measured = 1.5;
      s.target = 1.6;
      s.error = 0.1;
      s.tolerance = 0.02;
    }
    r.steps.push_back(s);
  }
  r.timeseries.columns = {"t", "step", "ref_x", "ref_y", "ref_z", "ref_roll", "ref_pitch", "ref_yaw",
                          "x", "y", "z", "roll", "pitch", "yaw", "ref_arm_1", "ref_arm_2", "ref_arm_3",
                          "arm_1", "arm_2", "arm_3", "T_1", "T_2", "T_3", "T_4", "alpha_1", "alpha_2",
                          "alpha_3", "alpha_4", "beta_1", "beta_2", "beta_3", "beta_4",
                          "cabinet/door_hinge"};
  for (int row = 0; row < 2; ++row) {
    for (std::size_t c = 0; c < r.timeseries.columns.size(); ++c) r.timeseries.data.push_back(row + 0.5 * c);
  }
  r.timeseries.data[5] = std::nan("");
  return r;
}

TEST(SimulationJson, IsSchemaValidWithTheContractColumns) {
  const Json j = Json::parse(SimulationToJson(Example(), "cabinet"));
  const std::vector<std::string> errors = Schema().Validate(j);
  EXPECT_TRUE(errors.empty()) << errors.front();
  EXPECT_EQ(j["format"], "uamp.sim/1");
  EXPECT_EQ(j["status"], "step_failed");
  EXPECT_EQ(j["failed_step"], 1);
  EXPECT_EQ(j["steps"][0]["check"], nullptr);
  EXPECT_EQ(j["steps"][1]["check"]["quantity"], "cabinet/door_hinge");
  EXPECT_EQ(j["timeseries"]["rate_hz"], 100.0);
  EXPECT_EQ(j["timeseries"]["columns"][20], "T_1");
  EXPECT_EQ(j["timeseries"]["columns"].back(), "cabinet/door_hinge");
  ASSERT_EQ(j["timeseries"]["data"].size(), 2u);
  EXPECT_EQ(j["timeseries"]["data"][0][5], nullptr);  // NaN
  EXPECT_EQ(j["timeseries"]["data"][1][2], 2.0);
}

TEST(SimulationJson, SchemaRejectsWhatTheWriterNeverWrites) {
  Json j = Json::parse(SimulationToJson(Example(), "cabinet"));
  j["status"] = "fine";
  EXPECT_FALSE(Schema().Validate(j).empty());
  j = Json::parse(SimulationToJson(Example(), "cabinet"));
  j["steps"][0].erase("tracking");
  EXPECT_FALSE(Schema().Validate(j).empty());
}

TEST(SimulationJson, TimingAndTimeSeriesCanBeLeftOut) {
  SimulationJsonOptions options;
  options.include_timing = false;
  options.include_timeseries = false;
  const Json j = Json::parse(SimulationToJson(Example(), "cabinet", options));
  EXPECT_FALSE(j.contains("timing"));
  EXPECT_FALSE(j.contains("timeseries"));
  EXPECT_TRUE(Schema().Validate(j).empty());
}

TEST(SimulationJson, CsvHasTheSameHeaderAndOneLinePerSample) {
  std::ostringstream csv;
  WriteTimeSeriesCsv(Example().timeseries, csv);
  std::istringstream in(csv.str());
  std::string header, first, second, extra;
  std::getline(in, header);
  std::getline(in, first);
  std::getline(in, second);
  EXPECT_FALSE(std::getline(in, extra));
  EXPECT_EQ(header.substr(0, 14), "t,step,ref_x,r");
  EXPECT_EQ(header.substr(header.size() - 19), ",cabinet/door_hinge");
  EXPECT_EQ(first.substr(0, 8), "0,0.5,1,");
  EXPECT_NE(first.find(",nan,"), std::string::npos) << first;
}

}  // namespace
}  // namespace uamp::proto
