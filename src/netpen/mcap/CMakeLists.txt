# mcap: an MCAP writer and reader (the MCAP specification, format "0"), zstd and lz4 chunks. Depends on
# io (atomic output files), libzstd and liblz4 (the LZ4 frame format).
netpen_add_library(mcap
  SOURCES crc32.cpp zstd.cpp lz4.cpp writer.cpp reader.cpp
  DEPS netpen::io PkgConfig::ZSTD PkgConfig::LZ4)
