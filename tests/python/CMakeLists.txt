# The Python package (python/: the native library, the client of `uamp serve`, the documents) under
# Debian's python3 with python3-pytest and python3-numpy (scripts/setup.sh), from <build>/python,
# against a real server. Not in a sanitizer or fuzzer build, which has no Python module (python/).
if(NOT TARGET uamp_python_native)
  return()
endif()
set(_uamp_python_environment
    "PYTHONPATH=${PROJECT_BINARY_DIR}/python;UAMP_EXECUTABLE=$<TARGET_FILE:uamp>;UAMP_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
add_test(NAME python_tests
         COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                 --ignore=${PROJECT_SOURCE_DIR}/python/tests/test_threads.py
                 ${PROJECT_SOURCE_DIR}/python/tests)
set_tests_properties(python_tests PROPERTIES LABELS "python;server" TIMEOUT 900
                     ENVIRONMENT "${_uamp_python_environment}")
# Two Python threads planning at once against one plan: timed, so alone on the machine.
add_test(NAME python_threads_test
         COMMAND ${Python_EXECUTABLE} -m pytest -q -s -p no:cacheprovider
                 ${PROJECT_SOURCE_DIR}/python/tests/test_threads.py)
set_tests_properties(python_threads_test PROPERTIES LABELS python TIMEOUT 300 RUN_SERIAL TRUE
                     ENVIRONMENT "${_uamp_python_environment}")
