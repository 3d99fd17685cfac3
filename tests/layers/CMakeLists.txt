# The layering of the libraries (planner/README.md): no include from a lower library to a higher
# one (check_includes.py, which also tests itself on a tree with known violations), and the shared
# libraries the module tests need (check_linked.py: control's and sim's tests need no OMPL and no
# NLopt, sim's no FCL either; a test of the model library alone, or of the symbolic layer, needs no FCL,
# OMPL, NLopt, urdfdom or Assimp).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME layers.includes
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_includes.py
                 ${PROJECT_SOURCE_DIR})
add_test(NAME layers.includes_self_test
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_includes.py --self-test)
set(_no_planning "libompl,libnlopt")
set(_sim_forbidden "libompl,libnlopt,libfcl")
set(_model_only "libompl,libnlopt,libfcl,liburdfdom,libassimp,libqhull,libode,libtinyxml2")
set(_linked_checks
  "$<TARGET_FILE:control_allocation_test>=${_no_planning}"
  "$<TARGET_FILE:control_arm_test>=${_no_planning}"
  "$<TARGET_FILE:control_vehicle_controller_test>=${_no_planning}"
  "$<TARGET_FILE:control_gimbal_test>=${_no_planning}"
  "$<TARGET_FILE:control_no_allocation_test>=${_no_planning}"
  "$<TARGET_FILE:sim_physics_test>=${_sim_forbidden}"
  "$<TARGET_FILE:sim_simulate_test>=${_sim_forbidden}"
  "$<TARGET_FILE:planner_kinematics_test>=${_model_only}"
  "$<TARGET_FILE:planner_vkc_test>=${_model_only}"
  "$<TARGET_FILE:planner_ik_test>=${_model_only}"
  "$<TARGET_FILE:symbolic_test>=${_model_only}")
add_test(NAME layers.linked_libraries
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_linked.py ${_linked_checks})
# The same check must fail on an executable that does link OMPL (the planner's sampling test).
add_test(NAME layers.linked_libraries_can_fail
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_linked.py
                 "$<TARGET_FILE:planner_sampling_test>=libompl")
set_tests_properties(layers.linked_libraries_can_fail PROPERTIES
                     PASS_REGULAR_EXPRESSION "planner_sampling_test needs libompl")
set_tests_properties(layers.includes layers.includes_self_test layers.linked_libraries
                     layers.linked_libraries_can_fail PROPERTIES LABELS layers)
