#pragma once
// Why a GStreamer pipeline did not open: the hint in CameraSource's and RtpH264Sender's errors.
// OpenCV 4.6 reports only "not opened" (GStreamer's own reason goes to stderr as an OpenCV warning),
// so the pipeline's element names are looked up in GStreamer's registry: through
// gst_element_factory_find, resolved at run time (dlsym) from the libgstreamer-1.0 that OpenCV's
// videoio has loaded. netpen does not link GStreamer itself; where the symbol is not there the hint
// is phrased from the pipeline alone.
#include <string>
#include <vector>

namespace netpen::video::detail {

// The element factory names of a gst-launch pipeline description, in order: the first word of each
// '!'-separated segment, skipping caps ("video/x-raw,..."), references to named elements ("t.") and
// quoted text.
std::vector<std::string> pipeline_elements(const std::string& pipeline);

// The Debian package that ships an element netpen's pipelines use ("" when not one of those).
std::string package_of_element(const std::string& element);

// A sentence for an error message: which elements are missing (and their packages), or, when none
// is or the registry cannot be asked, what to check.
std::string diagnose_pipeline(const std::string& pipeline);

}  // namespace netpen::video::detail
