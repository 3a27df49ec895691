# GoogleTest suites, one folder per component.
foreach(component faults runtime config math world plant sensors gnc cas tools)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/CMakeLists.txt)
    add_subdirectory(${component})
  endif()
endforeach()
