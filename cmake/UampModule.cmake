# uamp_add_module(NAME SOURCES... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# One library target per top-level module: `uamp_<name>` with alias `uamp::<name>`; public headers in
# <module>/include/uamp/<name>/, everything else private to the module.
function(uamp_add_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(uamp_${name} ${ARG_SOURCES})
  add_library(uamp::${name} ALIAS uamp_${name})
  target_include_directories(uamp_${name}
    PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_compile_features(uamp_${name} PUBLIC cxx_std_20)
  target_link_libraries(uamp_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE uamp::warnings ${ARG_PRIVATE_DEPS})
  set_target_properties(uamp_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  if(UAMP_FUZZ)
    target_compile_options(uamp_${name} PRIVATE -fsanitize=fuzzer-no-link)
  endif()
endfunction()

# uamp_add_test(NAME SOURCES... LIBS ...): a GoogleTest executable registered with CTest.
function(uamp_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} uamp::warnings GTest::gtest_main GTest::gmock)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${ARG_LABELS}"
                       ENVIRONMENT "UAMP_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()

# uamp_add_benchmark(NAME SOURCES... LIBS ...): a Google Benchmark executable in bench/.
function(uamp_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} uamp::warnings benchmark::benchmark)
endfunction()
