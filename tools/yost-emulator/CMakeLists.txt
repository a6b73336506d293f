# Yost 3-Space emulator: pure protocol state machine + a pty process.
add_library(ht_yost_emu STATIC yost_emu.c)
target_include_directories(ht_yost_emu PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ht_yost_emu PUBLIC ht_yost_proto PRIVATE ht_warnings)

add_executable(ht-yost-emulator emulator_main.c)
target_link_libraries(ht-yost-emulator PRIVATE ht_yost_emu ht_sim ht_dataset ht_lcmtypes ht_common ht_warnings)
