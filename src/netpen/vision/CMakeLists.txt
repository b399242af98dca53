netpen_add_library(vision
  SOURCES
  DEPS netpen::core netpen::io ${OpenCV_LIBS} apriltag::apriltag apriltag::apriltag-utils)
