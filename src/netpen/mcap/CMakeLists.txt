# mcap: an MCAP writer and reader (the MCAP specification, format "0"), zstd chunks. Depends on io
# (atomic output files) and libzstd.
netpen_add_library(mcap
  SOURCES crc32.cpp zstd.cpp writer.cpp reader.cpp
  DEPS netpen::io PkgConfig::ZSTD)
