add_executable(test_gnc_units test_gnc_units.cpp)
target_link_libraries(test_gnc_units PRIVATE auvsil_gnc_lib GTest::gtest_main)
gtest_discover_tests(test_gnc_units)

if(TARGET auvsil_gnc_node AND TARGET auvsil_sonar_wire)
  add_executable(test_gnc_node test_gnc_node.cpp)
  target_link_libraries(test_gnc_node PRIVATE auvsil_gnc_node auvsil_plant_lib
                                              auvsil_sonar_wire GTest::gtest_main)
  target_compile_definitions(test_gnc_node PRIVATE AUVSIL_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
  gtest_discover_tests(test_gnc_node PROPERTIES TIMEOUT 120)
endif()

add_executable(test_gnc_config test_gnc_config.cpp)
target_link_libraries(test_gnc_config PRIVATE auvsil_gnc_config GTest::gtest_main)
target_compile_definitions(test_gnc_config PRIVATE AUVSIL_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
gtest_discover_tests(test_gnc_config)

if(TARGET auvsil_navsensors_lib)
  add_executable(test_ains test_ains.cpp)
  target_link_libraries(test_ains PRIVATE auvsil_gnc_lib auvsil_navsensors_lib GTest::gtest_main)
  target_compile_definitions(test_ains PRIVATE AUVSIL_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
  gtest_discover_tests(test_ains PROPERTIES TIMEOUT 120)
endif()

add_executable(test_gnc_reference test_gnc_reference.cpp)
target_link_libraries(test_gnc_reference PRIVATE auvsil_gnc_lib GTest::gtest_main)
gtest_discover_tests(test_gnc_reference)

add_executable(test_gnc_altimeter test_gnc_altimeter.cpp)
target_link_libraries(test_gnc_altimeter PRIVATE auvsil_gnc_lib GTest::gtest_main)
gtest_discover_tests(test_gnc_altimeter)

if(TARGET auvsil_navsensors_lib)
  add_executable(test_current test_current.cpp)
  target_link_libraries(test_current PRIVATE auvsil_gnc_lib auvsil_navsensors_lib GTest::gtest_main)
  target_compile_definitions(test_current PRIVATE AUVSIL_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
  gtest_discover_tests(test_current)
endif()
