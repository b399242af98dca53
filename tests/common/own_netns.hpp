#pragma once
// For tests that open sockets: they must run in a network namespace of their own with only loopback
// (tests/common/in_netns.sh). REQUIRE_OWN_NAMESPACE() skips a test that was started elsewhere, so a
// test binary run by hand on a host can never reach a real interface.
#include <gtest/gtest.h>
#include <net/if.h>

#include <string>

namespace netpen::testing_netns {

// True when every network interface is `lo`.
inline bool only_loopback() {
  struct if_nameindex* names = ::if_nameindex();
  if (names == nullptr) return false;
  bool only_lo = true;
  for (const struct if_nameindex* n = names; n->if_index != 0; ++n) only_lo = only_lo && std::string(n->if_name) == "lo";
  ::if_freenameindex(names);
  return only_lo;
}

}  // namespace netpen::testing_netns

#define REQUIRE_OWN_NAMESPACE()                                                                          \
  if (!::netpen::testing_netns::only_loopback()) {                                                       \
    GTEST_SKIP() << "interfaces other than lo exist: run through tests/common/in_netns.sh (unshare -n)"; \
  }
