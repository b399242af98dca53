# bag: recorded data as input: ROS 1 bags (format 2.0; bz2 and lz4 chunks) and ROS 2 MCAP bags behind
# one BagSource, typed into netpen's own messages. Onboard-side: depends on core, mcap and ros2msg,
# libbz2 and liblz4; never on sim.
find_package(BZip2 REQUIRED)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
netpen_add_library(bag
  SOURCES md5.cpp decompress.cpp ros1_bag_reader.cpp bag_source.cpp typed_decode.cpp
  DEPS netpen::core netpen::mcap netpen::ros2msg BZip2::BZip2 PkgConfig::LZ4)
