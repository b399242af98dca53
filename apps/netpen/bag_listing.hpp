#pragma once
// What `netpen bag-info` prints, shared by the commands that read bags (their --list).
#include <string>

#include "netpen/bag/bag_source.hpp"

namespace netpen::app {

// Prints the bag's format, compression, topics (type, count, first/last log time, what netpen decodes
// each as) and time span; as one JSON object with `json`. Problems go to stderr, prefixed by `command`.
// Returns the number of problems.
std::size_t print_bag_listing(const bag::BagSource& bag, bool json, const std::string& command);

// Opens a bag, turning its errors into CommandError.
std::unique_ptr<bag::BagSource> open_bag_or_fail(const std::string& path);

}  // namespace netpen::app
