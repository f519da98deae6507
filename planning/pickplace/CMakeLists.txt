# planning/pickplace: the pickplace domain for the HPN engine (docs/architecture.md, "The planner and the domain"): its world
# state, fluents, nine operators, suggestors (grasps, pick and place motions, parking spaces) and
# the goal parser.
add_library(pickplace_domain
  domain.cc
  domain_context.cc
  domain_world.cc
  fluents.cc
  goal_parser.cc
  grasp_suggestor.cc
  motion_suggestors.cc
  operators.cc
  parking.cc
  parking_suggestor.cc
)
add_library(pickplace::domain ALIAS pickplace_domain)
target_include_directories(pickplace_domain PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pickplace_domain PUBLIC pickplace::hpn pickplace::motion)
pickplace_warnings(pickplace_domain)
