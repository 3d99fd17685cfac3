// Path resolution of task documents: package://uamp/, paths relative to the task file, and the server's
// model root, which nothing may leave (neither through `..` nor through symbolic links).

#include "uamp/proto/paths.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "task_rules.h"
#include "test_util.h"
#include "uamp/proto/task.h"

namespace uamp::proto {
namespace {

namespace fs = std::filesystem;

// A fresh folder tree for one test:
//   <tmp>/root/robot.urdf, <tmp>/root/sub/part.stl, <tmp>/root/out -> <tmp>/outside (symlink),
//   <tmp>/root/inner -> <tmp>/root/sub (symlink), <tmp>/root/escape.urdf -> <tmp>/outside/secret.urdf,
//   <tmp>/outside/secret.urdf
class ModelRoot : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    tmp_ = fs::temp_directory_path() / ("uamp_paths_test_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(tmp_);
    fs::create_directories(tmp_ / "root" / "sub");
    fs::create_directories(tmp_ / "outside");
    Touch(tmp_ / "root" / "robot.urdf");
    Touch(tmp_ / "root" / "sub" / "part.stl");
    Touch(tmp_ / "outside" / "secret.urdf");
    fs::create_directory_symlink(tmp_ / "outside", tmp_ / "root" / "out");
    fs::create_directory_symlink(tmp_ / "root" / "sub", tmp_ / "root" / "inner");
    fs::create_symlink(tmp_ / "outside" / "secret.urdf", tmp_ / "root" / "escape.urdf");
    root_ = fs::canonical(tmp_ / "root").string();
  }
  void TearDown() override { fs::remove_all(tmp_); }

  static void Touch(const fs::path& path) { std::ofstream(path) << "x"; }

  PathResolution Server(const std::string& written) const {
    return ResolveTaskPath(written, ModelRootContext(root_));
  }

  fs::path tmp_;
  std::string root_;
};

TEST_F(ModelRoot, AcceptsPathsInsideTheRoot) {
  EXPECT_EQ(Server("robot.urdf").path, root_ + "/robot.urdf");
  EXPECT_EQ(Server("sub/part.stl").path, root_ + "/sub/part.stl");
  EXPECT_EQ(Server("sub/../robot.urdf").path, root_ + "/robot.urdf");
  EXPECT_EQ(Server("./sub//part.stl").path, root_ + "/sub/part.stl");
  // A symbolic link that stays inside the root is fine.
  EXPECT_EQ(Server("inner/part.stl").path, root_ + "/sub/part.stl");
}

TEST_F(ModelRoot, RejectsDotDotEscapes) {
  for (const char* written : {"../outside/secret.urdf", "sub/../../outside/secret.urdf", "..", "../root/../../x"}) {
    const PathResolution resolved = Server(written);
    EXPECT_FALSE(resolved.ok()) << written;
    EXPECT_EQ(resolved.error, std::string("path \"") + written +
                                  "\" leaves the server's model root; give a path inside it or a package://uamp/ "
                                  "model");
  }
}

TEST_F(ModelRoot, RejectsSymbolicLinksThatLeaveTheRoot) {
  EXPECT_EQ(Server("out/secret.urdf").error,
            "path \"out/secret.urdf\" leaves the server's model root; give a path inside it or a package://uamp/ "
            "model");
  EXPECT_EQ(Server("escape.urdf").error,
            "path \"escape.urdf\" leaves the server's model root; give a path inside it or a package://uamp/ model");
}

TEST_F(ModelRoot, RejectsAbsolutePathsAndFileUris) {
  const std::string absolute = root_ + "/robot.urdf";  // Even one inside the root.
  EXPECT_EQ(Server(absolute).error,
            "absolute paths are not accepted by the server: give a path relative to its model root or a "
            "package://uamp/ model, got \"" + absolute + "\"");
  EXPECT_EQ(Server("file://" + absolute).error,
            "absolute paths are not accepted by the server: give a path relative to its model root or a "
            "package://uamp/ model, got \"file://" + absolute + "\"");
}

TEST_F(ModelRoot, MissingFilesDoNotRevealTheRoot) {
  const PathResolution resolved = Server("sub/nothing.urdf");
  EXPECT_EQ(resolved.error, "file \"sub/nothing.urdf\" does not exist in the server's model root");
  EXPECT_EQ(resolved.error.find(root_), std::string::npos);
  EXPECT_EQ(Server("sub").error, "\"sub\" is a folder, not a file");
}

TEST_F(ModelRoot, WithoutARootOnlyBundledModelsResolve) {
  const TaskContext context = ModelRootContext("");
  EXPECT_EQ(ResolveTaskPath("robot.urdf", context).error,
            "this server has no model root (start it with --models DIR), so \"robot.urdf\" cannot be resolved; "
            "use a package://uamp/ model");
  TaskContext bundled = context;
  bundled.data_dir = root_;
  EXPECT_EQ(ResolveTaskPath("package://uamp/sub/part.stl", bundled).path, root_ + "/sub/part.stl");
}

TEST_F(ModelRoot, PackagePathsStayInsideTheDataFolder) {
  TaskContext context = TaskFileContext((tmp_ / "task.json").string());
  context.data_dir = root_;
  EXPECT_TRUE(ResolveTaskPath("package://uamp/robot.urdf", context).ok());
  EXPECT_EQ(ResolveTaskPath("package://uamp/out/secret.urdf", context).error,
            "\"package://uamp/out/secret.urdf\" leaves the bundled data folder " + root_);
  EXPECT_EQ(ResolveTaskPath("package://uamp/../outside/secret.urdf", context).error,
            "\"package://uamp/../outside/secret.urdf\" leaves the bundled data folder " + root_);
}

TEST_F(ModelRoot, TaskFilePathsAreRelativeToTheTaskFileAndMayBeAbsolute) {
  const TaskContext context = TaskFileContext((tmp_ / "root" / "sub" / "task.json").string());
  EXPECT_EQ(ResolveTaskPath("part.stl", context).path, root_ + "/sub/part.stl");
  EXPECT_EQ(ResolveTaskPath("../robot.urdf", context).path, root_ + "/robot.urdf");
  const std::string secret = fs::canonical(tmp_ / "outside" / "secret.urdf").string();
  EXPECT_EQ(ResolveTaskPath(secret, context).path, secret);
  EXPECT_EQ(ResolveTaskPath("file://" + secret, context).path, secret);
}

TEST_F(ModelRoot, ParserReportsEscapesWithTheirPointer) {
  test::Json document = test::BaseTask();
  document["scene"][2]["urdf"] = "../outside/secret.urdf";
  document["robot"] = test::Json{{"urdf", "out/secret.urdf"}};
  TaskContext context = ModelRootContext(root_);
  context.data_dir = test::SourceDir();
  const TaskParseResult result = ParseTask(document.dump(), context);
  std::vector<std::string> lines;
  for (const Problem& problem : result.problems) lines.push_back(FormatProblem(problem));
  EXPECT_EQ(lines, (std::vector<std::string>{
                       "/robot/urdf: path \"out/secret.urdf\" leaves the server's model root; give a path inside "
                       "it or a package://uamp/ model",
                       "/scene/2/urdf: path \"../outside/secret.urdf\" leaves the server's model root; give a "
                       "path inside it or a package://uamp/ model"}));
}

TEST(DataDir, FollowsTheEnvironment) {
  const char* saved = std::getenv("UAMP_DATA_DIR");
  const std::string previous = saved ? saved : "";
  ::setenv("UAMP_DATA_DIR", "/somewhere/else", 1);
  EXPECT_EQ(DataDir(), "/somewhere/else");
  ::unsetenv("UAMP_DATA_DIR");
  EXPECT_EQ(DataDir(), UAMP_TEST_SOURCE_DIR);  // The build's default: the source tree.
  if (saved) ::setenv("UAMP_DATA_DIR", previous.c_str(), 1);
}

}  // namespace
}  // namespace uamp::proto
