# net: byte links over UDP and TCP (udpin/udpout/tcp/tcpin URLs) on non-blocking POSIX sockets.
# Used by the MAVLink and DVL endpoints; knows nothing of either protocol. Depends only on core.
netpen_add_library(net SOURCES link.cpp DEPS netpen::core)
