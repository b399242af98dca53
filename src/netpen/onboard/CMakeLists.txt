# onboard: what the vehicle believes (the onboard profile) and, later, the navigation stack that runs
# on it. Never depends on sim: the stack's configuration comes only from config/onboard/ files.
netpen_add_library(onboard
  SOURCES profile.cpp
  DEPS netpen::vision netpen::mapping netpen::estimation netpen::planning netpen::control netpen::model netpen::io)
