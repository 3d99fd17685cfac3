// Output files on a full disk: the command fails with the path and the system's reason, and the
// file that was there before is left exactly as it was, with no temporary file beside it. The disk
// is a small tmpfs filled to the brim (mounting it needs root: the test is skipped otherwise, and
// CI runs as root).

#include <gtest/gtest.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "test_util.h"

namespace uamp::cli {
namespace {

namespace fs = std::filesystem;

const char* kHopTask = R"({"format": "uamp.task/1", "name": "hop",
  "start": {"base": {"xyz": [0, 0, 1.0]}},
  "scene": [{"name": "floor", "box": {"size": [6, 6, 0.02]}, "pose": {"xyz": [0, 0, -0.01]}},
            {"name": "pillar", "cylinder": {"radius": 0.15, "length": 2.0}, "pose": {"xyz": [0.8, 0, 1.0]}}],
  "steps": [{"action": "goto", "base": {"xyz": [1.6, 0.1, 1.0]}}],
  "planner": {"seed": SEED, "waypoints": 12}})";

std::string HopTask(int seed) {
  std::string text = kHopTask;
  text.replace(text.find("SEED"), 4, std::to_string(seed));
  return text;
}

struct CommandRun {
  int exit_code = -1;
  std::string err;
};

CommandRun Uamp(const std::string& arguments, const fs::path& work) {
  const std::string command = "cd '" + work.string() + "' && '" + std::string(UAMP_EXECUTABLE) +
                              "' " + arguments + " >out.txt 2>err.txt </dev/null";
  const int status = std::system(command.c_str());
  CommandRun run;
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.err = test::ReadFile((work / "err.txt").string());
  return run;
}

// A tmpfs of `bytes` mounted on a fresh folder for the test's life.
class SmallDisk {
 public:
  explicit SmallDisk(std::size_t bytes)
      : path_(fs::temp_directory_path() / ("uamp_full_disk_" + std::to_string(::getpid()))) {
    fs::create_directories(path_);
    const std::string options = "size=" + std::to_string(bytes);
    mounted_ = ::mount("tmpfs", path_.c_str(), "tmpfs", 0, options.c_str()) == 0;
    if (!mounted_) error_ = std::strerror(errno);
  }
  ~SmallDisk() {
    if (mounted_) ::umount(path_.c_str());
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  bool mounted() const { return mounted_; }
  const std::string& error() const { return error_; }
  const fs::path& path() const { return path_; }

  // Fills every byte left with a filler file; returns how many bytes it took.
  std::size_t Fill() {
    std::FILE* filler = std::fopen((path_ / "filler").c_str(), "ab");
    if (filler == nullptr) return 0;
    std::setvbuf(filler, nullptr, _IONBF, 0);
    const std::vector<char> block(4096, 'x');
    std::size_t total = 0;
    while (std::fwrite(block.data(), 1, block.size(), filler) == block.size())
      total += block.size();
    for (int i = 0; i < 4096 && std::fputc('x', filler) != EOF; ++i) ++total;  // the last bytes
    std::fclose(filler);
    return total;
  }

  std::vector<std::string> Files() const {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(path_))
      names.push_back(entry.path().filename());
    return names;
  }

 private:
  fs::path path_;
  bool mounted_ = false;
  std::string error_;
};

class FullDisk : public ::testing::Test {
 protected:
  void SetUp() override {
    if (::geteuid() != 0) GTEST_SKIP() << "mounting a tmpfs needs root";
    disk_ = std::make_unique<SmallDisk>(8u << 20);
    if (!disk_->mounted()) GTEST_SKIP() << "cannot mount a tmpfs here: " << disk_->error();
    work_ = fs::temp_directory_path() / ("uamp_full_disk_work_" + std::to_string(::getpid()));
    fs::create_directories(work_);
    std::ofstream(work_ / "hop1.json") << HopTask(1);
    std::ofstream(work_ / "hop2.json") << HopTask(2);
  }
  void TearDown() override {
    std::error_code ignored;
    if (!work_.empty()) fs::remove_all(work_, ignored);
  }

  // What must hold after a write that found the disk full: the failure names the file and the
  // reason, the earlier file is unchanged and no temporary file is left.
  void ExpectRefusedAndIntact(const CommandRun& run, const std::string& file,
                              const std::string& before) {
    EXPECT_EQ(run.exit_code, 2) << run.err;
    EXPECT_NE(run.err.find("cannot write " + (disk_->path() / file).string() +
                           ": No space left on device"),
              std::string::npos)
        << run.err;
    EXPECT_EQ(test::ReadFile((disk_->path() / file).string()), before)
        << file << " was changed by the failed write";
    for (const std::string& name : disk_->Files()) {
      EXPECT_TRUE(name == "filler" || name == "plan.json" || name == "sim.json")
          << "left behind: " << name;
    }
  }

  std::unique_ptr<SmallDisk> disk_;
  fs::path work_;
};

TEST_F(FullDisk, APlanThatDoesNotFitLeavesThePreviousPlanIntact) {
  const std::string plan = (disk_->path() / "plan.json").string();
  const CommandRun first = Uamp("plan hop1.json --no-timing -o " + plan, work_);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const std::string before = test::ReadFile(plan);
  ASSERT_GT(before.size(), 1000u);
  EXPECT_GT(disk_->Fill(), 0u);
  const CommandRun second = Uamp("plan hop2.json --no-timing -o " + plan, work_);
  ExpectRefusedAndIntact(second, "plan.json", before);
}

TEST_F(FullDisk, ASimulationThatDoesNotFitLeavesThePreviousResultIntact) {
  const CommandRun planned = Uamp("plan hop1.json --no-timing -o plan1.json", work_);
  ASSERT_EQ(planned.exit_code, 0) << planned.err;
  const std::string sim = (disk_->path() / "sim.json").string();
  const CommandRun first = Uamp("simulate hop1.json plan1.json --no-timing -o " + sim, work_);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const std::string before = test::ReadFile(sim);
  ASSERT_GT(before.size(), 1000u);
  EXPECT_GT(disk_->Fill(), 0u);
  const CommandRun second =
      Uamp("simulate hop1.json plan1.json -o " + sim, work_);  // with timing: differs
  ExpectRefusedAndIntact(second, "sim.json", before);
}

TEST_F(FullDisk, PlanAndSimulateLeavesEveryEarlierOutputIntact) {
  const fs::path out = disk_->path() / "run";
  const CommandRun first = Uamp("plan-and-simulate hop1.json --out " + out.string(), work_);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  std::vector<std::pair<std::string, std::string>> before;
  for (const char* name : {"plan.json", "sim.json", "timeseries.csv", "report.html"}) {
    before.emplace_back(name, test::ReadFile((out / name).string()));
    ASSERT_FALSE(before.back().second.empty()) << name;
  }
  EXPECT_GT(disk_->Fill(), 0u);
  const CommandRun second = Uamp("plan-and-simulate hop2.json --out " + out.string(), work_);
  EXPECT_EQ(second.exit_code, 2) << second.err;
  EXPECT_NE(second.err.find(": No space left on device"), std::string::npos) << second.err;
  for (const auto& [name, text] : before) {
    EXPECT_EQ(test::ReadFile((out / name).string()), text) << name << " was changed";
  }
  for (const auto& entry : fs::directory_iterator(out)) {
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos)
        << "left behind: " << entry.path();
  }
}

}  // namespace
}  // namespace uamp::cli
