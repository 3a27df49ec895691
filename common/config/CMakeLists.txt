# auvsil_config: checked YAML getters and the scenario loader.
add_library(auvsil_config STATIC src/yaml.cpp src/scenario.cpp)
target_include_directories(auvsil_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                                ${PROJECT_SOURCE_DIR}/common/runtime/include)
target_link_libraries(auvsil_config PUBLIC yaml-cpp)

# Header-only limits shared with the components (auvsil/config/cas_limits.hpp).
add_library(auvsil_config_limits INTERFACE)
target_include_directories(auvsil_config_limits INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
