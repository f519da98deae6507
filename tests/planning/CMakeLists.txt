add_subdirectory(hpn)
add_subdirectory(motion)
