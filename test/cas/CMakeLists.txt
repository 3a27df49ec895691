# CAS unit tests: pure library, no bus.
add_executable(test_cas
  test_sonar_ice.cpp
  test_reflexive.cpp
  test_edge.cpp
  test_modes.cpp
  test_mode_logic.cpp
  test_progress.cpp
  test_params.cpp
  test_params_defaults.cpp
  test_noise_robustness.cpp)
target_link_libraries(test_cas PRIVATE auvsil_cas_lib auvsil_cas_config GTest::gtest_main)
target_compile_definitions(test_cas PRIVATE AUVSIL_CAS_YAML="${PROJECT_SOURCE_DIR}/config/cas/cas.yaml")
gtest_discover_tests(test_cas DISCOVERY_TIMEOUT 30)
