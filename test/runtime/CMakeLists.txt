add_executable(test_runtime test_runtime_unit.cpp test_lockstep.cpp test_channel_faults.cpp
                            test_run_info.cpp)
target_link_libraries(test_runtime PRIVATE auvsil_testnode_lib auvsil_config GTest::gtest_main)
target_compile_definitions(test_runtime PRIVATE
  AUVSIL_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
  AUVSIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_runtime auvsil_clock auvsil_testnode)
gtest_discover_tests(test_runtime PROPERTIES TIMEOUT 120)
