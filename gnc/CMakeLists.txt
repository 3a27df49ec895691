# auvsil_gnc_lib: navigation, LOS guidance, autopilots, fin allocation, bottom
# follower, depth control (pure algorithms). auvsil_gnc: the node.
add_library(auvsil_gnc_lib STATIC
  src/linear_model.cpp src/allocation.cpp src/autopilot.cpp src/guidance.cpp
  src/bottom_follower.cpp src/navigation.cpp src/ains.cpp src/design_model.cpp
  src/current_estimator.cpp
  src/reference.cpp)
target_include_directories(auvsil_gnc_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(auvsil_gnc_lib PUBLIC auvsil_vehicle_model auvsil_math auvsil_faults_lib
                                            Eigen3::Eigen)

# Config loading (config/gnc/gnc.yaml, the design model, the navigation sensors' datasheets)
# apart from the pure algorithms.
add_library(auvsil_gnc_config STATIC src/gnc_config.cpp)
target_link_libraries(auvsil_gnc_config PUBLIC auvsil_gnc_lib auvsil_config auvsil_vehicle_config)

# The node.
if(TARGET auvsil_runtime)
  add_library(auvsil_gnc_node STATIC node/gnc_node.cpp)
  target_link_libraries(auvsil_gnc_node PUBLIC auvsil_gnc_config auvsil_runtime auvsil_lcmtypes)
  add_executable(auvsil_gnc node/main.cpp)
  target_link_libraries(auvsil_gnc PRIVATE auvsil_gnc_node)
endif()

# Benchmark (prints figures).
add_executable(bench_gnc bench/bench_gnc.cpp)
target_link_libraries(bench_gnc PRIVATE auvsil_gnc_config)
