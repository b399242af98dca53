# control: controller interface, the paper's NFC and PID, NFC with disturbance observer, super-twisting
# SMC, wrench limiting and the YAML factory. Onboard: never depends on sim.
netpen_add_library(control
  SOURCES controller.cpp wrench_limiter.cpp nfc.cpp nfc_dob.cpp pid.cpp stsmc.cpp load.cpp
  DEPS netpen::model netpen::io)
