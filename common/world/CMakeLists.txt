# auvsil_world: terrain and ice grids (ESRI ASCII), exact ray casting, least distance.
add_library(auvsil_world STATIC src/asc.cpp src/world.cpp)
target_include_directories(auvsil_world PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                               ${PROJECT_SOURCE_DIR}/common/runtime/include)
target_link_libraries(auvsil_world PUBLIC Eigen3::Eigen)
target_compile_options(auvsil_world PRIVATE -O3)

# The world of a scenario file (adds the config loader).
if(TARGET auvsil_config)
  add_library(auvsil_world_scenario STATIC src/scenario_world.cpp)
  target_link_libraries(auvsil_world_scenario PUBLIC auvsil_world auvsil_config)
endif()
