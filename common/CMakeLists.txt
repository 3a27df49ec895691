# Shared libraries: node runtime, config loading, math, world model.
foreach(part faults runtime config math world)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
