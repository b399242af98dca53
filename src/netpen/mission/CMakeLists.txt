# mission: the SIL runner (scheduler, wiring, metrics) and scenario loading. The top of the tree:
# it is the only library that sees both the simulator and the onboard stack, and it keeps them
# apart: onboard components receive only sensor messages.
netpen_add_library(mission
  SOURCES metrics.cpp scenario.cpp sim_environment.cpp observers.cpp fault_report.cpp sil_runner.cpp report.cpp survey.cpp mcap_observer.cpp dds_observer.cpp flight_score.cpp inspection_eval.cpp
  DEPS netpen::sim netpen::onboard netpen::rosbridge netpen::mapping netpen::estimation netpen::planning netpen::control)
