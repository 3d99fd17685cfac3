# Warning flags for the project's own targets (never for third-party code, which is included as SYSTEM).
add_library(uamp_warnings INTERFACE)
target_compile_options(uamp_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                       -Wold-style-cast -Wcast-align -Woverloaded-virtual
                       -Wimplicit-fallthrough -Wno-missing-field-initializers)
if(UAMP_WARNINGS_AS_ERRORS)
  target_compile_options(uamp_warnings INTERFACE -Werror)
endif()
add_library(uamp::warnings ALIAS uamp_warnings)

# Sanitizers: -DUAMP_SANITIZE=address,undefined (or thread). Applied to every target.
set(UAMP_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined or thread")
if(UAMP_SANITIZE)
  add_compile_options(-fsanitize=${UAMP_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${UAMP_SANITIZE})
endif()

# Fuzzers: -DUAMP_FUZZ=ON (clang only) builds the tests/fuzz/ fuzzers (scripts/fuzz.sh) and gives
# the module libraries (uamp_add_module) and the fuzzers libFuzzer's coverage instrumentation; the
# tests are not instrumented (they need no coverage feedback, and it would slow their build).
# Combine with UAMP_SANITIZE=address,undefined.
option(UAMP_FUZZ "Build the libFuzzer fuzzers of tests/fuzz (clang only)" OFF)
if(UAMP_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "UAMP_FUZZ needs clang (CC=clang CXX=clang++), not ${CMAKE_CXX_COMPILER_ID}")
endif()
