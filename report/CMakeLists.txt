# report: the self-contained report.html of `uamp plan-and-simulate` (a 3-D replay of the plan and the
# simulation, and plots of the simulated tracking). The page's own code (web/) and the vendored
# JavaScript libraries (vendor/, see vendor/VERSIONS.md) are embedded into the library at build time.
set(_report_assets
  kPageHtml=${CMAKE_CURRENT_SOURCE_DIR}/web/report.html
  kPageCss=${CMAKE_CURRENT_SOURCE_DIR}/web/report.css
  kPageJs=${CMAKE_CURRENT_SOURCE_DIR}/web/report.js
  kThreeJs=${CMAKE_CURRENT_SOURCE_DIR}/vendor/three.report.min.js
  kUplotJs=${CMAKE_CURRENT_SOURCE_DIR}/vendor/uPlot.iife.min.js
  kUplotCss=${CMAKE_CURRENT_SOURCE_DIR}/vendor/uPlot.min.css)
set(_report_asset_files)
foreach(entry IN LISTS _report_assets)
  string(REGEX REPLACE "^[^=]*=" "" path "${entry}")
  list(APPEND _report_asset_files "${path}")
endforeach()
set(_report_assets_cpp ${CMAKE_CURRENT_BINARY_DIR}/report_assets.cpp)
add_custom_command(
  OUTPUT ${_report_assets_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${_report_assets_cpp} "-DASSETS=${_report_assets}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed.cmake
  DEPENDS ${_report_asset_files} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed.cmake
  COMMENT "Embedding the report page's assets"
  VERBATIM)

uamp_add_module(report
  SOURCES
    src/report.cpp
    src/replay.cpp
    ${_report_assets_cpp}
  PUBLIC_DEPS uamp::sim uamp::model
  PRIVATE_DEPS uamp::model_io uamp::dep::json)
