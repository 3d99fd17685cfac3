# The Python package (python/uamp: the client of `uamp serve` and the documents) under Debian's
# python3 with python3-pytest and python3-numpy (scripts/setup.sh), against a real server.
find_program(UAMP_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH
             DOC "Debian's python3, which has python3-pytest and python3-numpy")
if(UAMP_SYSTEM_PYTHON)
  add_test(NAME python_tests
           COMMAND ${UAMP_SYSTEM_PYTHON} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/python/tests)
  set_tests_properties(python_tests PROPERTIES LABELS "python;server" TIMEOUT 600
                       ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/python;UAMP_EXECUTABLE=$<TARGET_FILE:uamp>;UAMP_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
else()
  add_test(NAME python_tests COMMAND sh -c "echo '/usr/bin/python3 not found: install python3' >&2; exit 1")
endif()
