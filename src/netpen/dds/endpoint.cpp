#include "netpen/dds/endpoint.hpp"

#include <thread>

#include "netpen/dds/names.hpp"
#include "netpen/dds/raw_type.hpp"

namespace netpen::dds {

namespace {

struct Qos {
  explicit Qos(const TopicQos& q) : p(make_qos(q)) {}
  ~Qos() { dds_delete_qos(p); }
  Qos(const Qos&) = delete;
  Qos& operator=(const Qos&) = delete;
  dds_qos_t* p;
};

// A topic of the raw type; `type` receives the sertype the topic uses (Cyclone may substitute an
// equal one it already has).
dds_entity_t create_topic(Participant& pp, const std::string& name, std::string_view ros_type, const dds_qos_t* qos,
                          const ddsi_sertype** type) {
  ddsi_sertype* st = detail::make_raw_sertype(dds_type_name(ros_type));
  const dds_entity_t t = dds_create_topic_sertype(pp.handle(), name.c_str(), &st, qos, nullptr, nullptr);
  if (t < 0) {
    ddsi_sertype_unref(st);
    check(t, "cannot create DDS topic " + name);
  }
  if (type) *type = st;
  return t;
}

template <class F>
bool poll_until(std::chrono::milliseconds timeout, F done) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() >= end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

}  // namespace

RawWriter::RawWriter(Participant& pp, std::string_view ros_topic, std::string_view ros_type, const TopicQos& q)
    : topic_(dds_topic_name(ros_topic)) {
  const Qos qos(q);
  topic_entity_ = create_topic(pp, topic_, ros_type, qos.p, &type_);
  writer_ = dds_create_writer(pp.handle(), topic_entity_, qos.p, nullptr);
  if (writer_ < 0) {
    const dds_return_t rc = writer_;
    dds_delete(topic_entity_);
    check(rc, "cannot create a DDS writer on " + topic_);
  }
}

RawWriter::~RawWriter() {
  dds_delete(writer_);
  dds_delete(topic_entity_);
}

void RawWriter::write(std::span<const std::uint8_t> cdr) {
  // dds_writecdr takes over the serdata's reference.
  check(dds_writecdr(writer_, detail::make_raw_serdata(type_, cdr)), "DDS write on " + topic_);
}

bool RawWriter::wait_for_acks(std::chrono::milliseconds timeout) {
  return dds_wait_for_acks(writer_, DDS_MSECS(timeout.count())) == DDS_RETCODE_OK;
}

int RawWriter::matched() const {
  dds_publication_matched_status_t st{};
  check(dds_get_publication_matched_status(writer_, &st), "DDS matched status of " + topic_);
  return static_cast<int>(st.current_count);
}

bool RawWriter::wait_for_matched(int n, std::chrono::milliseconds timeout) const {
  return poll_until(timeout, [&] { return matched() >= n; });
}

RawReader::RawReader(Participant& pp, std::string_view ros_topic, std::string_view ros_type, const TopicQos& q)
    : topic_(dds_topic_name(ros_topic)) {
  const Qos qos(q);
  topic_entity_ = create_topic(pp, topic_, ros_type, qos.p, nullptr);
  reader_ = dds_create_reader(pp.handle(), topic_entity_, qos.p, nullptr);
  if (reader_ < 0) {
    const dds_return_t rc = reader_;
    dds_delete(topic_entity_);
    check(rc, "cannot create a DDS reader on " + topic_);
  }
  condition_ = dds_create_readcondition(reader_, DDS_ANY_STATE);
  waitset_ = dds_create_waitset(pp.handle());
  if (condition_ < 0 || waitset_ < 0 || dds_waitset_attach(waitset_, condition_, 0) < 0) {
    if (waitset_ > 0) dds_delete(waitset_);
    dds_delete(reader_);
    dds_delete(topic_entity_);
    throw DdsError("cannot create a DDS wait set on " + topic_);
  }
}

RawReader::~RawReader() {
  dds_delete(waitset_);
  dds_delete(reader_);  // and its read condition
  dds_delete(topic_entity_);
}

std::size_t RawReader::take(std::size_t max, const std::function<void(std::span<const std::uint8_t>)>& fn) {
  constexpr std::uint32_t kBatch = 16;
  std::size_t seen = 0;
  while (seen < max) {
    ddsi_serdata* data[kBatch] = {};
    dds_sample_info_t info[kBatch];
    const auto want = static_cast<std::uint32_t>(std::min<std::size_t>(kBatch, max - seen));
    const dds_return_t n = check(dds_takecdr(reader_, data, want, info, DDS_ANY_STATE), "DDS take on " + topic_);
    for (dds_return_t i = 0; i < n; ++i) {
      if (info[i].valid_data) {
        ++seen;
        fn(detail::raw_serdata_bytes(data[i]));
      }
      ddsi_serdata_unref(data[i]);
    }
    if (n < static_cast<dds_return_t>(want)) break;
  }
  return seen;
}

bool RawReader::wait(std::chrono::milliseconds timeout) {
  const dds_return_t n = dds_waitset_wait(waitset_, nullptr, 0, DDS_MSECS(timeout.count()));
  return check(n, "DDS wait on " + topic_) > 0;
}

int RawReader::matched() const {
  dds_subscription_matched_status_t st{};
  check(dds_get_subscription_matched_status(reader_, &st), "DDS matched status of " + topic_);
  return static_cast<int>(st.current_count);
}

bool RawReader::wait_for_matched(int n, std::chrono::milliseconds timeout) const {
  return poll_until(timeout, [&] { return matched() >= n; });
}

}  // namespace netpen::dds
