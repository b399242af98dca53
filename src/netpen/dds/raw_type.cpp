#include "netpen/dds/raw_type.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <new>
#include <vector>

#include <dds/ddsi/ddsi_keyhash.h>
#include <dds/ddsi/q_radmin.h>

namespace netpen::dds::detail {

namespace {

// A sample as dds_read/dds_take would hand it out (netpen itself takes serdata with dds_takecdr).
struct RawSample {
  std::vector<std::uint8_t> bytes;
};

struct RawSertype {
  ddsi_sertype c;  // first: Cyclone sees a ddsi_sertype*
};

struct RawSerdata {
  ddsi_serdata c;  // first: Cyclone sees a ddsi_serdata*
  std::vector<std::uint8_t> bytes;
};

RawSerdata* as_raw(ddsi_serdata* d) { return reinterpret_cast<RawSerdata*>(d); }
const RawSerdata* as_raw(const ddsi_serdata* d) { return reinterpret_cast<const RawSerdata*>(d); }

extern const ddsi_serdata_ops kSerdataOps;

// ---- serdata ------------------------------------------------------------------------------------------
RawSerdata* new_serdata(const ddsi_sertype* type, ddsi_serdata_kind kind) {
  auto* d = new RawSerdata;
  ddsi_serdata_init(&d->c, type, kind);
  d->c.hash = type->serdata_basehash;  // keyless: every sample is the one instance
  return d;
}

// Pads to a multiple of 4 and records the count in the options' low two bits (byte 3 of the header).
void pad(std::vector<std::uint8_t>& b) {
  const std::size_t n = (4 - b.size() % 4) % 4;
  b.resize(b.size() + n, 0);
  if (n > 0 && b.size() >= 4) b[3] = static_cast<std::uint8_t>((b[3] & ~0x3u) | n);
}

uint32_t sd_get_size(const ddsi_serdata* d) { return static_cast<uint32_t>(as_raw(d)->bytes.size()); }

bool sd_eqkey(const ddsi_serdata*, const ddsi_serdata*) { return true; }

void sd_free(ddsi_serdata* d) { delete as_raw(d); }

ddsi_serdata* sd_from_ser(const ddsi_sertype* type, ddsi_serdata_kind kind, const nn_rdata* frag, size_t size) {
  RawSerdata* d = new_serdata(type, kind);
  d->bytes.resize(size);
  // The fragments cover [0, size) in order and may overlap; copy each new part once.
  std::uint32_t off = 0;
  for (; frag != nullptr; frag = frag->nextfrag) {
    if (frag->maxp1 <= off) continue;
    const unsigned char* payload = NN_RMSG_PAYLOADOFF(frag->rmsg, NN_RDATA_PAYLOAD_OFF(frag));
    const std::uint32_t end = std::min<std::uint32_t>(frag->maxp1, static_cast<std::uint32_t>(size));
    if (end > off) std::memcpy(d->bytes.data() + off, payload + (off - frag->min), end - off);
    off = std::max(off, end);
  }
  return &d->c;
}

ddsi_serdata* sd_from_ser_iov(const ddsi_sertype* type, ddsi_serdata_kind kind, ddsrt_msg_iovlen_t niov,
                              const ddsrt_iovec_t* iov, size_t size) {
  RawSerdata* d = new_serdata(type, kind);
  d->bytes.reserve(size);
  for (ddsrt_msg_iovlen_t i = 0; i < niov && d->bytes.size() < size; ++i) {
    const auto* p = static_cast<const std::uint8_t*>(iov[i].iov_base);
    const std::size_t n = std::min<std::size_t>(iov[i].iov_len, size - d->bytes.size());
    d->bytes.insert(d->bytes.end(), p, p + n);
  }
  return &d->c;
}

ddsi_serdata* sd_from_keyhash(const ddsi_sertype* type, const ddsi_keyhash*) {
  RawSerdata* d = new_serdata(type, SDK_KEY);  // keyless: the key is empty
  d->bytes = {0x00, 0x01, 0x00, 0x00};
  return &d->c;
}

ddsi_serdata* sd_from_sample(const ddsi_sertype* type, ddsi_serdata_kind kind, const void* sample) {
  RawSerdata* d = new_serdata(type, kind);
  if (kind == SDK_DATA) d->bytes = static_cast<const RawSample*>(sample)->bytes;
  if (d->bytes.size() < 4) d->bytes = {0x00, 0x01, 0x00, 0x00};
  pad(d->bytes);
  return &d->c;
}

void sd_to_ser(const ddsi_serdata* d, size_t off, size_t sz, void* buf) {
  const auto& b = as_raw(d)->bytes;
  const std::size_t n = off < b.size() ? std::min(sz, b.size() - off) : 0;
  if (n > 0) std::memcpy(buf, b.data() + off, n);
  if (n < sz) std::memset(static_cast<char*>(buf) + n, 0, sz - n);
}

ddsi_serdata* sd_to_ser_ref(const ddsi_serdata* d, size_t off, size_t sz, ddsrt_iovec_t* ref) {
  // bytes is padded to a multiple of 4, so [off, off + sz) (sz <= alignup4(size) - off) is inside it.
  ref->iov_base = const_cast<std::uint8_t*>(as_raw(d)->bytes.data()) + off;
  ref->iov_len = static_cast<ddsrt_iov_len_t>(sz);
  return ddsi_serdata_ref(d);
}

void sd_to_ser_unref(ddsi_serdata* d, const ddsrt_iovec_t*) { ddsi_serdata_unref(d); }

bool sd_to_sample(const ddsi_serdata* d, void* sample, void**, void*) {
  if (d->kind != SDK_DATA) return true;
  static_cast<RawSample*>(sample)->bytes = as_raw(d)->bytes;
  return true;
}

ddsi_serdata* sd_to_untyped(const ddsi_serdata* d) {
  RawSerdata* u = new_serdata(d->type, SDK_KEY);
  u->c.type = nullptr;
  u->bytes = {0x00, 0x01, 0x00, 0x00};
  return &u->c;
}

bool sd_untyped_to_sample(const ddsi_sertype*, const ddsi_serdata*, void*, void**, void*) { return true; }

size_t sd_print(const ddsi_sertype*, const ddsi_serdata* d, char* buf, size_t size) {
  const int n = std::snprintf(buf, size, "%zu bytes of CDR", as_raw(d)->bytes.size());
  return n < 0 ? 0 : static_cast<size_t>(n);
}

void sd_get_keyhash(const ddsi_serdata*, ddsi_keyhash* buf, bool) { std::memset(buf->value, 0, sizeof buf->value); }

const ddsi_serdata_ops kSerdataOps = {
    sd_eqkey,     sd_get_size,     sd_from_ser,       sd_from_ser_iov,      sd_from_keyhash, sd_from_sample,
    sd_to_ser,    sd_to_ser_ref,   sd_to_ser_unref,   sd_to_sample,         sd_to_untyped,   sd_untyped_to_sample,
    sd_free,      sd_print,        sd_get_keyhash,    nullptr /* iox size */, nullptr /* iox */};

// ---- sertype ------------------------------------------------------------------------------------------
void st_free(ddsi_sertype* t) {
  ddsi_sertype_fini(t);
  delete reinterpret_cast<RawSertype*>(t);
}

void st_zero_samples(const ddsi_sertype*, void* samples, size_t count) {
  auto* s = static_cast<RawSample*>(samples);
  for (size_t i = 0; i < count; ++i) s[i].bytes.clear();
}

void st_realloc_samples(void** ptrs, const ddsi_sertype*, void* old, size_t oldcount, size_t count) {
  auto* fresh = new RawSample[count];
  auto* prev = static_cast<RawSample*>(old);
  for (size_t i = 0; i < std::min(oldcount, count); ++i) fresh[i] = std::move(prev[i]);
  delete[] prev;
  for (size_t i = 0; i < count; ++i) ptrs[i] = &fresh[i];
}

void st_free_samples(const ddsi_sertype*, void** ptrs, size_t count, dds_free_op_t op) {
  if (count == 0 || ptrs[0] == nullptr) return;
  if (op & DDS_FREE_ALL_BIT) {
    delete[] static_cast<RawSample*>(ptrs[0]);
  } else if (op & DDS_FREE_CONTENTS_BIT) {
    for (size_t i = 0; i < count; ++i) static_cast<RawSample*>(ptrs[i])->bytes.clear();
  }
}

bool st_equal(const ddsi_sertype*, const ddsi_sertype*) { return true; }  // the generic part (name, ops) decides
uint32_t st_hash(const ddsi_sertype*) { return 0; }

size_t st_serialized_size(const ddsi_sertype*, const void* sample) { return static_cast<const RawSample*>(sample)->bytes.size(); }

bool st_serialize_into(const ddsi_sertype*, const void* sample, void* dst, size_t dst_size) {
  const auto& b = static_cast<const RawSample*>(sample)->bytes;
  if (dst_size < b.size()) return false;
  std::memcpy(dst, b.data(), b.size());
  return true;
}

const ddsi_sertype_ops kSertypeOps = {
    ddsi_sertype_v0, nullptr /* arg */, st_free, st_zero_samples, st_realloc_samples, st_free_samples, st_equal, st_hash,
    nullptr /* type_id */, nullptr /* type_map */, nullptr /* type_info */, nullptr /* derive */, st_serialized_size,
    st_serialize_into};

}  // namespace

ddsi_sertype* make_raw_sertype(const std::string& dds_type_name) {
  auto* t = new RawSertype;
  std::memset(&t->c, 0, sizeof t->c);
  ddsi_sertype_init(&t->c, dds_type_name.c_str(), &kSertypeOps, &kSerdataOps, /*topickind_no_key=*/true);
  t->c.allowed_data_representation = DDS_DATA_REPRESENTATION_FLAG_XCDR1;
  return &t->c;
}

ddsi_serdata* make_raw_serdata(const ddsi_sertype* type, std::span<const std::uint8_t> cdr) {
  RawSerdata* d = new_serdata(type, SDK_DATA);
  d->bytes.assign(cdr.begin(), cdr.end());
  pad(d->bytes);
  return &d->c;
}

std::span<const std::uint8_t> raw_serdata_bytes(const ddsi_serdata* d) {
  if (d == nullptr || d->ops != &kSerdataOps || d->kind != SDK_DATA) return {};
  return as_raw(d)->bytes;
}

}  // namespace netpen::dds::detail
