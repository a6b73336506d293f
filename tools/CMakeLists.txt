add_subdirectory(sim)
add_subdirectory(datasets)
add_subdirectory(yost-emulator)
add_subdirectory(launcher)
