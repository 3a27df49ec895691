# auvsil_faults_lib: the fault model shared by every node (targets, kinds, checks,
# schedule, seeded draws). Pure C++: no LCM, no files.
add_library(auvsil_faults_lib STATIC src/faults.cpp)
target_include_directories(auvsil_faults_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
