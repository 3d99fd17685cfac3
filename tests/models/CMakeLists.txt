# The bundled models (models/): every URDF passes urdfdom's check_urdf, the checked-in files are
# what models/generate.py writes, and models_test checks the naming contract, the masses, the
# grasp frames and collision clearances.
set(_uamp_models_dir ${PROJECT_SOURCE_DIR}/models)
file(GLOB _uamp_urdfs CONFIGURE_DEPENDS ${_uamp_models_dir}/*.urdf ${_uamp_models_dir}/objects/*.urdf)

find_program(UAMP_CHECK_URDF check_urdf DOC "urdfdom's check_urdf (Debian package liburdfdom-tools)")
foreach(urdf IN LISTS _uamp_urdfs)
  file(RELATIVE_PATH rel ${_uamp_models_dir} ${urdf})
  string(REGEX REPLACE "\\.urdf$" "" stem ${rel})
  string(REPLACE "/" "." stem ${stem})
  if(UAMP_CHECK_URDF)
    add_test(NAME models.check_urdf.${stem} COMMAND ${UAMP_CHECK_URDF} ${urdf})
  else()
    add_test(NAME models.check_urdf.${stem}
             COMMAND sh -c "echo 'check_urdf not found: install liburdfdom-tools' >&2; exit 1")
  endif()
  set_tests_properties(models.check_urdf.${stem} PROPERTIES LABELS models)
endforeach()

find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME models.generated_files_up_to_date
           COMMAND Python3::Interpreter ${_uamp_models_dir}/generate.py --check)
else()
  add_test(NAME models.generated_files_up_to_date
           COMMAND sh -c "echo 'python3 not found: cannot check models/generate.py' >&2; exit 1")
endif()
set_tests_properties(models.generated_files_up_to_date PROPERTIES LABELS models)

uamp_add_test(models_test SOURCES models_test.cpp
              LIBS uamp::dep::urdfdom uamp::dep::tinyxml2 uamp::dep::fcl Eigen3::Eigen
              LABELS models)
target_compile_definitions(models_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The same models through the project's own importer, checked against the urdfdom reading.
uamp_add_test(models_import_test SOURCES import_test.cpp
              LIBS uamp::model_io uamp::dep::urdfdom Eigen3::Eigen LABELS models)
target_compile_definitions(models_import_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
