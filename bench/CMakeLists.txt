# Google Benchmark micro-benchmarks, one folder per module.
foreach(module planner control sim server)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
