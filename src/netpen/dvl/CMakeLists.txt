# dvl: the Water Linked DVL A50/A125 JSON protocol (report parser, encoder, commands) and its TCP client
# and server on net/. Onboard-side: core, io, net and nlohmann_json only; docs/dvl.md.
netpen_add_library(dvl SOURCES protocol.cpp client.cpp
  DEPS netpen::core netpen::io netpen::net nlohmann_json::nlohmann_json)
