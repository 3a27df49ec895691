# Programs that assemble the components (the top layer, docs/design.md "Layers").
# auvsil_host: every node in one process on memq://, with the same lockstep.
add_subdirectory(host)
