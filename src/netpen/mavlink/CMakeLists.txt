# mavlink: the MAVLink v2 codec (table, frames, stream parser). Depends only on core; it does no I/O.
# The UDP/TCP endpoints it is carried over are in net/ (netpen/net/link.hpp).
netpen_add_library(mavlink SOURCES codec.cpp parser.cpp DEPS netpen::core)
