# plant: 6-DOF vehicle dynamics (thesis chapter 3), actuators, current, truth clearance.
set(_plant_world_src "")
if(TARGET auvsil_world AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/clearance.cpp)
  set(_plant_world_src src/clearance.cpp)
endif()

add_library(auvsil_plant_lib STATIC
  src/plant.cpp
  src/open_loop.cpp
  src/faults.cpp
  ${_plant_world_src})
target_include_directories(auvsil_plant_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(auvsil_plant_lib PUBLIC auvsil_vehicle_config auvsil_math auvsil_faults_lib
                                              Eigen3::Eigen yaml-cpp)
if(_plant_world_src)
  target_link_libraries(auvsil_plant_lib PUBLIC auvsil_world)
  target_compile_definitions(auvsil_plant_lib PUBLIC AUVSIL_PLANT_HAS_WORLD=1)
endif()

# The program side of open-loop runs: the inputs file read from disk (the library above
# opens no files).
add_library(auvsil_plant_files STATIC src/open_loop_file.cpp)
target_link_libraries(auvsil_plant_files PUBLIC auvsil_plant_lib auvsil_config)

# The node (library for in-process hosts and tests) and its binary; open-loop runs work
# without the runtime.
set(_plant_node OFF)
if(TARGET auvsil_runtime AND TARGET auvsil_world_scenario AND _plant_world_src)
  set(_plant_node ON)
  add_library(auvsil_plant_node STATIC src/plant_node.cpp)
  target_link_libraries(auvsil_plant_node PUBLIC auvsil_plant_lib auvsil_runtime auvsil_lcmtypes
                                                 auvsil_world_scenario)
endif()
add_executable(auvsil_plant src/main.cpp)
target_link_libraries(auvsil_plant PRIVATE auvsil_plant_lib auvsil_plant_files)
if(_plant_node)
  target_link_libraries(auvsil_plant PRIVATE auvsil_plant_node)
  target_compile_definitions(auvsil_plant PRIVATE AUVSIL_PLANT_NODE=1)
endif()

add_executable(bench_plant bench/bench_plant.cpp)
target_link_libraries(bench_plant PRIVATE auvsil_plant_lib)
