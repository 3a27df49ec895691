# The vehicle description shared by the components: the 6-DOF model's parameters and
# equations (thesis ch. 3; the plant integrates them as the truth, gnc designs on its own
# copy), and the navigation sensors' datasheet figures (the emulator draws errors from them,
# the aided inertial navigation is tuned on them). Depends on common/ only.
add_library(auvsil_vehicle_model STATIC src/params.cpp src/model.cpp)
target_include_directories(auvsil_vehicle_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(auvsil_vehicle_model PUBLIC auvsil_math Eigen3::Eigen)

# The file loaders (YAML), apart from the pure equations.
add_library(auvsil_vehicle_config STATIC src/params_yaml.cpp src/nav_sensors_config.cpp
                                         src/sonar_mounts.cpp)
target_link_libraries(auvsil_vehicle_config PUBLIC auvsil_vehicle_model auvsil_config yaml-cpp)
