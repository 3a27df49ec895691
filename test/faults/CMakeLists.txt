add_executable(test_faults test_faults.cpp)
target_link_libraries(test_faults PRIVATE auvsil_faults_lib GTest::gtest_main)
gtest_discover_tests(test_faults)
