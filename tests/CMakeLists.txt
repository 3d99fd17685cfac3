# One folder of tests per module; each folder's CMakeLists.txt registers its GoogleTest executables.
foreach(module models symbolic planner control crosscheck sim exec proto report server cli cluster python system fuzz soak layers)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
