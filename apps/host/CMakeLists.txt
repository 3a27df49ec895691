# auvsil_host: every node in one process on memq://, with the same lockstep.
add_executable(auvsil_host host_main.cpp)
target_link_libraries(auvsil_host PRIVATE auvsil_plant_node auvsil_sonar_node auvsil_gnc_node
                                          auvsil_cas_node auvsil_navsensors_node auvsil_runtime)
