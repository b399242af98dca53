# replay: runs onboard::NavigationStack on a recorded sensor log. A runner with file I/O, like the SIL
# runner, but it links the onboard stack only: never sim.
netpen_add_library(replay
  SOURCES replay.cpp
  DEPS netpen::onboard netpen::rosbridge netpen::mapping netpen::io)
