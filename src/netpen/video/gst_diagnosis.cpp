#include "netpen/video/gst_diagnosis.hpp"

#include <dlfcn.h>

#include <cctype>
#include <utility>

namespace netpen::video::detail {

std::vector<std::string> pipeline_elements(const std::string& pipeline) {
  // Split on '!' outside quotes.
  std::vector<std::string> segments(1);
  char quote = 0;
  for (const char c : pipeline) {
    if (quote) {
      if (c == quote) quote = 0;
      segments.back() += c;
    } else if (c == '"' || c == '\'') {
      quote = c;
      segments.back() += c;
    } else if (c == '!') {
      segments.emplace_back();
    } else {
      segments.back() += c;
    }
  }
  std::vector<std::string> names;
  for (const std::string& s : segments) {
    std::size_t b = 0;
    while (b < s.size() && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
    std::size_t e = b;
    while (e < s.size() && !std::isspace(static_cast<unsigned char>(s[e]))) ++e;
    const std::string word = s.substr(b, e - b);
    if (word.empty() || word.find('/') != std::string::npos || word.find('=') != std::string::npos ||
        word.find('"') != std::string::npos || word.find('(') != std::string::npos || word.back() == '.')
      continue;  // caps, a property, a reference to a named element
    const std::size_t comma = word.find(',');
    names.push_back(comma == std::string::npos ? word : word.substr(0, comma));
  }
  return names;
}

std::string package_of_element(const std::string& element) {
  static const std::pair<const char*, const char*> kTable[] = {
      {"appsrc", "gstreamer1.0-plugins-base"},      {"appsink", "gstreamer1.0-plugins-base"},
      {"videoconvert", "gstreamer1.0-plugins-base"}, {"videoscale", "gstreamer1.0-plugins-base"},
      {"videotestsrc", "gstreamer1.0-plugins-base"}, {"decodebin", "gstreamer1.0-plugins-base"},
      {"udpsrc", "gstreamer1.0-plugins-good"},       {"udpsink", "gstreamer1.0-plugins-good"},
      {"rtpjitterbuffer", "gstreamer1.0-plugins-good"}, {"rtph264depay", "gstreamer1.0-plugins-good"},
      {"rtph264pay", "gstreamer1.0-plugins-good"},   {"rtspsrc", "gstreamer1.0-plugins-good"},
      {"v4l2src", "gstreamer1.0-plugins-good"},      {"jpegdec", "gstreamer1.0-plugins-good"},
      {"x264enc", "gstreamer1.0-plugins-ugly"},      {"avdec_h264", "gstreamer1.0-libav"},
      {"h264parse", "gstreamer1.0-plugins-bad"},
  };
  for (const auto& [name, package] : kTable)
    if (element == name) return package;
  return "";
}

namespace {

// gst_element_factory_find / gst_object_unref from the GStreamer OpenCV loaded; null when absent.
struct Registry {
  using Find = void* (*)(const char*);
  using Unref = void (*)(void*);
  using Initialized = int (*)();
  Find find = nullptr;
  Unref unref = nullptr;
};

Registry registry() {
  Registry r;
  r.find = reinterpret_cast<Registry::Find>(dlsym(RTLD_DEFAULT, "gst_element_factory_find"));
  r.unref = reinterpret_cast<Registry::Unref>(dlsym(RTLD_DEFAULT, "gst_object_unref"));
  // Before gst_init every lookup fails; OpenCV initialises GStreamer on its first GStreamer open.
  const auto initialized = reinterpret_cast<Registry::Initialized>(dlsym(RTLD_DEFAULT, "gst_is_initialized"));
  if (!r.find || !r.unref || !initialized || !initialized()) r = Registry{};
  return r;
}

std::string with_package(const std::string& element) {
  const std::string package = package_of_element(element);
  return package.empty() ? "'" + element + "'" : "'" + element + "' (install " + package + ")";
}

}  // namespace

std::string diagnose_pipeline(const std::string& pipeline) {
  const std::vector<std::string> names = pipeline_elements(pipeline);
  const Registry r = registry();
  if (r.find) {
    std::string missing;
    for (const std::string& n : names) {
      void* factory = r.find(n.c_str());
      if (factory) {
        r.unref(factory);
        continue;
      }
      missing += (missing.empty() ? "" : ", ") + with_package(n);
    }
    if (!missing.empty()) return "GStreamer has no element " + missing;
    return "every element exists (GStreamer's reason is in OpenCV's warning on stderr): check the properties and "
           "caps, the device or port, and run the pipeline with gst-launch-1.0";
  }
  std::string known;
  for (const std::string& n : names)
    if (!package_of_element(n).empty()) known += (known.empty() ? "" : ", ") + with_package(n);
  return "check each element with gst-inspect-1.0" + (known.empty() ? std::string() : ": " + known) +
         "; GStreamer's reason is in OpenCV's warning on stderr";
}

}  // namespace netpen::video::detail
