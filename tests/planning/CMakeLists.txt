add_subdirectory(hpn)
add_subdirectory(motion)
add_subdirectory(pickplace)
