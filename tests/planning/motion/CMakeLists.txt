# FCL is the reference of the collision checker's comparison test only (the library stays FCL-free).
find_package(fcl REQUIRED)
pickplace_test(motion_test
  SOURCES
    collision_checker_test.cc
    distance_grid_test.cc
    ik_test.cc
    path_contact_test.cc
    pick_place_test.cc
  LIBS pickplace::motion fcl octomap octomath)
