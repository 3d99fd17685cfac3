# The report page: the replay's world state (against the planner's own kinematics), the embedded data,
# and the page opened in headless Chromium (browser_check.py over the DevTools protocol).
uamp_add_test(report_test SOURCES report_test.cpp
              LIBS uamp::report uamp::proto uamp::planner uamp::dep::json Eigen3::Eigen LABELS report)
target_compile_definitions(report_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

find_program(UAMP_CHROMIUM NAMES chromium chromium-browser)
find_package(Python3 COMPONENTS Interpreter)
uamp_add_test(report_browser_test SOURCES report_browser_test.cpp
              LIBS uamp::report uamp::proto uamp::planner uamp::dep::json Eigen3::Eigen LABELS report browser)
target_compile_definitions(report_browser_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           UAMP_CHROMIUM="${UAMP_CHROMIUM}" UAMP_PYTHON="${Python3_EXECUTABLE}"
                           UAMP_BROWSER_CHECK="${CMAKE_CURRENT_SOURCE_DIR}/browser_check.py")

# A small tool that writes a report from task, plan and simulation files (tests and the benchmark use it).
add_executable(uamp_render_report render_report.cpp)
target_link_libraries(uamp_render_report PRIVATE uamp::report uamp::proto uamp::sim uamp::planner uamp::warnings)
