# planning/hpn: the generic HPN engine (fluents, goals, operators with suggestors and abstraction
# levels, regression search, hierarchical planning with execution monitoring, the plan tree).
# Knows nothing of the world model, cabinets or robots: only the C++ standard library.
add_library(pickplace_hpn
  abstraction.cc
  fluent.cc
  goal.cc
  hpn.cc
  operator.cc
  plan_tree.cc
  search.cc
)
add_library(pickplace::hpn ALIAS pickplace_hpn)
target_include_directories(pickplace_hpn PUBLIC ${PROJECT_SOURCE_DIR})
pickplace_warnings(pickplace_hpn)
