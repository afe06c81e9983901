// The network of a DDS test: the test executable's own domain (CMake gives each one in
// TASC_TEST_DDS_DOMAIN) and a namespace of its own process (rt/<tag><pid>/tasc/...), so that
// parallel test processes never meet.
#pragma once

#include <tasc/dds/participant.hpp>

#include <unistd.h>

#include <cstdlib>
#include <string>

namespace tasc::test {

inline dds::NetworkSettings dds_test_network(const std::string& tag, int default_domain) {
  dds::NetworkSettings n;
  const char* d = std::getenv("TASC_TEST_DDS_DOMAIN");
  n.domain_id = d ? std::atoi(d) : default_domain;
  n.ns = tag + std::to_string(getpid()) + "/tasc";
  return n;
}

}  // namespace tasc::test
