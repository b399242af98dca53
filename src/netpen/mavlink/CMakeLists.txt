# mavlink: the MAVLink v2 codec (table, frames, stream parser) and the UDP/TCP link endpoints.
# Depends only on core; the codec does no I/O, the Link does I/O only.
netpen_add_library(mavlink SOURCES codec.cpp parser.cpp link.cpp DEPS netpen::core)
