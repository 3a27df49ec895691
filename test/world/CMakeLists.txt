add_executable(test_world test_asc.cpp test_world.cpp)
target_link_libraries(test_world PRIVATE auvsil_world GTest::gtest_main)
gtest_discover_tests(test_world DISCOVERY_TIMEOUT 30)
