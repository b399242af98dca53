# video: the camera stream (BlueOS RTP H.264 over UDP, RTSP, V4L2, files, GStreamer pipelines) through
# OpenCV's videoio (GStreamer, V4L2 and FFmpeg backends), and the RTP H.264 sender the simulated vehicle
# streams with. Onboard-side: depends on core only (and OpenCV); never on sim. docs/video.md.
netpen_add_library(video SOURCES camera_url.cpp camera_source.cpp rtp_sender.cpp gst_diagnosis.cpp
  DEPS netpen::core opencv_core opencv_imgproc opencv_videoio Threads::Threads ${CMAKE_DL_LIBS})
