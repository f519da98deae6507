pickplace_test(domain_test
  SOURCES
    domain_test.cc
    fluents_test.cc
    goal_parser_test.cc
    parking_test.cc
    support_test.cc
    swap_test.cc
    truth_executor.cc
  LIBS pickplace::domain pickplace::worldmodel)
