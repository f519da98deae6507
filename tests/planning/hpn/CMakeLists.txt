pickplace_test(hpn_test
  SOURCES
    fluent_test.cc
    goal_test.cc
    hpn_test.cc
    operator_test.cc
    plan_tree_test.cc
    search_test.cc
    toy_domain.cc
  LIBS pickplace::hpn)
