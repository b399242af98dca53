# findings: detections placed on the believed net, merged into findings with an uncertainty,
# coverage of the net (arc length x depth), fouling per panel, and their JSON/GeoJSON outputs.
# Onboard: never depends on sim/ and never sees ground truth (docs/inspection.md).
netpen_add_library(findings
  SOURCES params.cpp placement.cpp coverage.cpp finding_mapper.cpp output.cpp
  DEPS netpen::inspect netpen::vision netpen::io netpen::core nlohmann_json::nlohmann_json ${OpenCV_LIBS})
