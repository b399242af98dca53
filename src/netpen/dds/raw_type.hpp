#pragma once
// The serialised-data type netpen registers with Cyclone DDS for every topic (the way rmw_cyclonedds
// does it): a ddsi_sertype whose samples are the CDR bytes themselves, so what goes on the wire is
// exactly what ros2msg::encode wrote (the 4-byte encapsulation header CDR_LE 00 01 plus the XCDR1
// body) and what a reader takes is the bytes a peer sent, decoded (and checked) by ros2msg::decode.
// The types are @final and keyless: one instance per topic, no key hash. Payloads are padded to a
// multiple of 4 with zeros and the padding count is put in the header's options (XTypes 7.6.3.1.2),
// as DDSI requires of a DATA submessage; ros2msg::decode accepts those trailing bytes.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsi/ddsi_sertype.h>

namespace netpen::dds::detail {

// A new sertype named `dds_type_name` (reference count 1; dds_create_topic_sertype takes it over).
ddsi_sertype* make_raw_sertype(const std::string& dds_type_name);

// A serdata of `type` holding `cdr` (encapsulation header included), padded as above; reference 1.
ddsi_serdata* make_raw_serdata(const ddsi_sertype* type, std::span<const std::uint8_t> cdr);

// The payload a serdata of the raw type holds (as received: header, body and any padding); empty for
// a serdata of another type or one without data.
std::span<const std::uint8_t> raw_serdata_bytes(const ddsi_serdata* d);

}  // namespace netpen::dds::detail
