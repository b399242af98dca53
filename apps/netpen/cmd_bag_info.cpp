// netpen bag-info BAG [--json]: what a ROS 1 bag (.bag) or ROS 2 MCAP bag (.mcap) holds: topics, types,
// message counts, time span, compression, and the problems found reading it (docs/bags.md).
#include <cstdio>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "bag_listing.hpp"
#include "commands.hpp"
#include "netpen/bag/typed_decode.hpp"
#include "netpen/mcap/records.hpp"

namespace netpen::app {

std::unique_ptr<bag::BagSource> open_bag_or_fail(const std::string& path) {
  try {
    return bag::open_bag(path);
  } catch (const bag::BagError& e) {
    throw CommandError(e.what());
  } catch (const mcap::McapError& e) {
    throw CommandError(e.what());
  }
}

namespace {
// Exact: integer seconds and nanoseconds of a log time.
std::string stamp(Time t) {
  char b[40];
  std::snprintf(b, sizeof b, "%lld.%09lld", static_cast<long long>(t / kNanosecondsPerSecond), static_cast<long long>(t % kNanosecondsPerSecond));
  return b;
}
}  // namespace

std::size_t print_bag_listing(const bag::BagSource& b, bool json, const std::string& command) {
  Time first = 0, last = 0;
  std::uint64_t total = 0;
  for (const auto& t : b.topics()) {
    if (t.count == 0) continue;
    first = total == 0 ? t.first_ns : std::min(first, t.first_ns);
    last = std::max(last, t.last_ns);
    total += t.count;
  }
  const auto problems = b.problems();
  if (json) {
    nlohmann::json topics = nlohmann::json::array();
    for (const auto& t : b.topics()) {
      topics.push_back({{"topic", t.topic},
                        {"type", t.type},
                        {"encoding", t.encoding_name},
                        {"count", t.count},
                        {"first_ns", t.first_ns},
                        {"last_ns", t.last_ns},
                        {"decoded_as", bag::to_string(bag::kind_of(t))}});
    }
    const nlohmann::json j{{"path", b.path()},        {"format", b.format()},   {"compression", b.compression()},
                           {"messages", total},       {"start_ns", first},      {"end_ns", last},
                           {"duration_s", to_seconds(last - first)}, {"topics", topics}, {"problems", problems}};
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("bag:         %s\n", b.path().c_str());
    std::printf("format:      %s\n", b.format().c_str());
    for (const auto& c : b.compression()) std::printf("compression: %s\n", c.c_str());
    std::printf("messages:    %llu in %zu topics\n", static_cast<unsigned long long>(total), b.topics().size());
    if (total > 0) {
      std::printf("time span:   %s .. %s s (%.3f s)\n", stamp(first).c_str(), stamp(last).c_str(), to_seconds(last - first));
    }
    std::printf("%-40s %-44s %8s %12s  %s\n", "topic", "type", "count", "duration_s", "netpen reads it as");
    for (const auto& t : b.topics()) {
      std::printf("%-40s %-44s %8llu %12.3f  %s\n", t.topic.c_str(), t.type.c_str(), static_cast<unsigned long long>(t.count),
                  to_seconds(t.last_ns - t.first_ns), bag::to_string(bag::kind_of(t)));
    }
  }
  for (const auto& p : problems) std::fprintf(stderr, "netpen %s: warning: %s\n", command.c_str(), p.c_str());
  return problems.size();
}

namespace {

struct BagInfoOpts {
  std::string bag;
  bool json = false;
};

void run_bag_info(const BagInfoOpts& o) {
  const auto b = open_bag_or_fail(o.bag);
  const std::size_t problems = print_bag_listing(*b, o.json, "bag-info");
  if (problems > 0) throw CommandError(o.bag + ": " + std::to_string(problems) + " problem(s) reading the bag (listed above); the listing shows what could be read");
}

}  // namespace

void register_bag_info(CLI::App& app) {
  auto o = std::make_shared<BagInfoOpts>();
  CLI::App* sub = app.add_subcommand(
      "bag-info", "List what a ROS 1 bag (format 2.0) or ROS 2 MCAP bag holds: topics, types, counts, time span, "
                  "compression, and what netpen decodes each topic as");
  sub->add_option("bag", o->bag, "the bag file (.bag or .mcap; the format is read from the file)")->required();
  sub->add_flag("--json", o->json, "one JSON object instead of the table");
  sub->callback([o] { run_bag_info(*o); });
}

}  // namespace netpen::app
