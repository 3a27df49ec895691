# Collision avoidance system (thesis ch. 10): the pure library, its YAML loader, the node.
add_library(auvsil_cas_lib STATIC
  src/params.cpp
  src/sonar.cpp
  src/echo_filter.cpp
  src/health.cpp
  src/ice_detection.cpp
  src/reflexive.cpp
  src/edge_follower.cpp
  src/waypoint_check.cpp
  src/progress.cpp
  src/mode_logic.cpp
  src/cas.cpp)
target_include_directories(auvsil_cas_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(auvsil_cas_lib PUBLIC auvsil_math auvsil_config_limits Eigen3::Eigen)

add_library(auvsil_cas_config STATIC src/params_yaml.cpp)
target_include_directories(auvsil_cas_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(auvsil_cas_config PUBLIC auvsil_cas_lib yaml-cpp)

# The node needs the runtime (being written by the coordinator): build it once it exists.
if(TARGET auvsil_runtime)
  add_library(auvsil_cas_node STATIC src/node/cas_node.cpp)
  target_include_directories(auvsil_cas_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(auvsil_cas_node PUBLIC auvsil_cas_config auvsil_runtime auvsil_config
                                               auvsil_lcmtypes auvsil_vehicle_config)
  add_executable(auvsil_cas src/node/main.cpp)
  target_link_libraries(auvsil_cas PRIVATE auvsil_cas_node)
endif()

add_executable(bench_cas bench/bench_cas.cpp)
target_link_libraries(bench_cas PRIVATE auvsil_cas_lib)
