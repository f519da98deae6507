# planning: the generic HPN engine (hpn/), motion (motion/) and the pickplace domain (pickplace/),
# one library each (DESIGN.md section 2). Depends on worldmodel, OMPL and FCL only.
add_subdirectory(hpn)
add_subdirectory(motion)
add_subdirectory(pickplace)
