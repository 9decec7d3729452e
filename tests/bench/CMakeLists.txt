# Benchmarks: built by scripts/test.sh, run by hand (scripts/bench.sh) in Release.
foreach(module protocol mapping planner sim_clients server)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
