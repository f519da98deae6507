# planning: the generic HPN engine (hpn/), motion (motion/) and the pickplace domain (pickplace/),
# one library each (docs/architecture.md, "Layers"). Depends on worldmodel, OMPL and FCL only.
add_subdirectory(hpn)
add_subdirectory(motion)
add_subdirectory(pickplace)
