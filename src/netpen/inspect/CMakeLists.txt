# inspect: net inspection on single images (twine, mesh openings, damage candidates, fouling).
# Onboard: never depends on sim/ and never sees ground truth. OpenCV imgproc only.
netpen_add_library(inspect
  SOURCES net_inspector.cpp
  DEPS netpen::core netpen::io ${OpenCV_LIBS})
