# auvsil_runtime: the node runtime (lockstep driver, clock master, bus URLs, node main).
add_library(auvsil_runtime STATIC
  src/node.cpp src/cli.cpp src/bus.cpp src/control_socket.cpp src/driver.cpp src/master.cpp src/main.cpp src/host.cpp
  src/fault_replayer.cpp src/run_info.cpp
  ${AUVSIL_LCM_DOCS_CPP})
target_include_directories(auvsil_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(auvsil_runtime PUBLIC auvsil_lcmtypes auvsil_config auvsil_faults_lib Threads::Threads)

# The clock master process.
add_executable(auvsil_clock src/clock_main.cpp)
target_link_libraries(auvsil_clock PRIVATE auvsil_runtime)

# A small configurable participant for the runtime's tests and benchmarks.
add_library(auvsil_testnode_lib STATIC src/testnode.cpp)
target_include_directories(auvsil_testnode_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(auvsil_testnode_lib PUBLIC auvsil_runtime)
add_executable(auvsil_testnode src/testnode_main.cpp)
target_link_libraries(auvsil_testnode PRIVATE auvsil_testnode_lib)

add_executable(bench_lockstep_memq bench/bench_lockstep_memq.cpp)
target_link_libraries(bench_lockstep_memq PRIVATE auvsil_testnode_lib)

# Fault-log replayer (tools/sil.sh run --faults LOG).
add_executable(auvsil_faults src/faults_main.cpp)
target_link_libraries(auvsil_faults PRIVATE auvsil_runtime)

# The run logger (a lockstep participant; lcm-logger format).
add_executable(auvsil_logger src/logger_main.cpp)
target_link_libraries(auvsil_logger PRIVATE auvsil_runtime)

# Replays a run log into chosen nodes (tools/sil.sh replay-into; docs/replay.md).
add_executable(auvsil_replay src/replay_main.cpp)
target_link_libraries(auvsil_replay PRIVATE auvsil_runtime)
