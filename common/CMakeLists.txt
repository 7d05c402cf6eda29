add_subdirectory(log)
add_subdirectory(cli)
add_subdirectory(mesh)
add_subdirectory(haptics)
