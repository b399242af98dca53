# bag: recorded data as input: ROS 1 bags (format 2.0; bz2 and lz4 chunks) and ROS 2 MCAP bags behind
# one BagSource, typed into netpen's own messages; camera messages as grey images and camera models
# (image_convert.hpp). Onboard-side: depends on core, mcap, ros2msg, vision (OpenCV), libbz2 and liblz4;
# never on sim.
find_package(BZip2 REQUIRED)
netpen_add_library(bag
  SOURCES md5.cpp decompress.cpp approximate_sync.cpp ros1_bag_reader.cpp bag_source.cpp typed_decode.cpp image_convert.cpp
  DEPS netpen::core netpen::mcap netpen::ros2msg netpen::vision opencv_imgcodecs opencv_imgproc BZip2::BZip2 PkgConfig::LZ4)
