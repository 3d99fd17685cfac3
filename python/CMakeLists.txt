# The Python package `uamp` (python/README.md): the pure-Python client and documents (python/uamp)
# and the native module uamp._native (pybind11, for Debian's python3). Everything lands in
# <build>/python/uamp, importable with PYTHONPATH=<build>/python.
# Not in a sanitizer or fuzzer build: an instrumented module cannot load into an uninstrumented
# interpreter.
if(UAMP_SANITIZE OR UAMP_FUZZ OR NOT UAMP_BUILD_PYTHON)
  return()
endif()
set(PYBIND11_FINDPYTHON ON)
set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Debian's python3, which the module is built for")
find_package(pybind11 2.10 CONFIG REQUIRED)

pybind11_add_module(uamp_python_native MODULE src/native.cpp)
set_target_properties(uamp_python_native PROPERTIES
  OUTPUT_NAME _native
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python/uamp)
target_link_libraries(uamp_python_native PRIVATE uamp::proto uamp::sim uamp::planner uamp::warnings)

# The pure-Python files beside the module, copied on every build (so an edit reaches the tree).
file(GLOB _uamp_python_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/uamp/*.py)
set(_uamp_python_copies)
foreach(source IN LISTS _uamp_python_sources)
  get_filename_component(name ${source} NAME)
  set(copy ${PROJECT_BINARY_DIR}/python/uamp/${name})
  add_custom_command(OUTPUT ${copy} COMMAND ${CMAKE_COMMAND} -E copy ${source} ${copy}
                     DEPENDS ${source} VERBATIM)
  list(APPEND _uamp_python_copies ${copy})
endforeach()
add_custom_target(uamp_python ALL DEPENDS ${_uamp_python_copies} uamp_python_native)
