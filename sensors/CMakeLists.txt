# Sonar emulator: pure algorithms (auvsil_sonar_lib, no message types), its wire side
# (auvsil_sonar_wire: readings and images to LCM messages), the node (auvsil_sonar), the
# benchmark.
# Intel ISA-L (Debian libisal-dev) deflates the FLS image's PNG: ~3x zlib's speed, same size.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ISAL REQUIRED IMPORTED_TARGET libisal)
add_library(auvsil_sonar_lib STATIC src/sonar.cpp src/sonar_config.cpp src/fls_image.cpp
                             src/png_palette.cpp)
target_include_directories(auvsil_sonar_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(auvsil_sonar_lib SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(auvsil_sonar_lib PUBLIC auvsil_world auvsil_math auvsil_config auvsil_faults_lib
                                              ${OpenCV_LIBS} PkgConfig::ISAL)
target_compile_options(auvsil_sonar_lib PRIVATE -O3)

add_library(auvsil_sonar_wire STATIC src/sonar_wire.cpp)
target_link_libraries(auvsil_sonar_wire PUBLIC auvsil_sonar_lib auvsil_lcmtypes)

# The node (needs the runtime and the scenario loader).
if(TARGET auvsil_runtime AND TARGET auvsil_world_scenario)
  add_library(auvsil_sonar_node STATIC src/sonar_node.cpp)
  target_link_libraries(auvsil_sonar_node PUBLIC auvsil_sonar_lib auvsil_sonar_wire
                                                auvsil_world_scenario auvsil_runtime)
  add_executable(auvsil_sonar src/main.cpp)
  target_link_libraries(auvsil_sonar PRIVATE auvsil_sonar_node)
endif()

# Navigation sensors: the emulator (needs the world for the DVL's beams; its datasheet figures
# are the vehicle description's, auvsil_vehicle_config) and the node.
add_library(auvsil_navsensors_lib STATIC src/nav_sensors.cpp)
target_include_directories(auvsil_navsensors_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(auvsil_navsensors_lib PUBLIC auvsil_vehicle_config auvsil_world auvsil_math
                                                   auvsil_faults_lib)
if(TARGET auvsil_runtime AND TARGET auvsil_world_scenario)
  add_library(auvsil_navsensors_node STATIC src/nav_sensors_node.cpp)
  target_link_libraries(auvsil_navsensors_node PUBLIC auvsil_navsensors_lib auvsil_sonar_lib
                                                      auvsil_world_scenario auvsil_runtime)
  add_executable(auvsil_navsensors src/nav_sensors_main.cpp)
  target_link_libraries(auvsil_navsensors PRIVATE auvsil_navsensors_node)
endif()

add_executable(bench_sonar bench/bench_sonar.cpp)
target_link_libraries(bench_sonar PRIVATE auvsil_sonar_lib)
target_compile_options(bench_sonar PRIVATE -O3)
