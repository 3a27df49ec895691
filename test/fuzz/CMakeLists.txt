# Fuzz targets (docs/fuzzing.md). With AUVSIL_FUZZ=ON (preset fuzz: clang, libFuzzer, ASan,
# UBSan) each target is a fuzzer fuzz_<name>; otherwise each is linked with replay_main.cpp
# into replay_<name>, and ctest fuzz_replay_<name> runs it over test/fuzz/corpus/<name>.
set(_fuzz_targets asc yaml fault_log messages)
set(_fuzz_libs_asc auvsil_world)
set(_fuzz_libs_yaml auvsil_plant_node auvsil_plant_files auvsil_sonar_node auvsil_navsensors_node auvsil_gnc_node
                    auvsil_cas_node)
set(_fuzz_libs_fault_log auvsil_runtime)
set(_fuzz_libs_messages ${_fuzz_libs_yaml})

add_custom_target(fuzz_targets)
foreach(t ${_fuzz_targets})
  if(AUVSIL_FUZZ)
    set(exe fuzz_${t})
    add_executable(${exe} fuzz_${t}.cpp)
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
    target_compile_definitions(${exe} PRIVATE AUVSIL_FUZZING=1)
  else()
    set(exe replay_${t})
    add_executable(${exe} fuzz_${t}.cpp replay_main.cpp)
  endif()
  target_link_libraries(${exe} PRIVATE ${_fuzz_libs_${t}} auvsil_runtime)
  target_compile_definitions(${exe} PRIVATE AUVSIL_FUZZ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(fuzz_targets ${exe})
  if(NOT AUVSIL_FUZZ AND AUVSIL_BUILD_TESTS)
    add_test(NAME fuzz_replay_${t}
             COMMAND ${exe} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t}
                     ${CMAKE_CURRENT_SOURCE_DIR}/crashes/${t})
    set_tests_properties(fuzz_replay_${t} PROPERTIES TIMEOUT 300)
  endif()
endforeach()
