// Typed contact states from their strings, for tests.
#pragma once

#include <string>

#include <gtest/gtest.h>

#include "common/contact/state.h"

namespace virep::testing {

/// Parses a state string; a malformed one fails the test (and gives N).
inline contact::CompositeState State(const std::string& s) {
  auto r = contact::ParseState(s);
  EXPECT_TRUE(r.ok()) << s << ": " << r.status().ToString();
  return r.ok() ? *r : contact::CompositeState();
}

}  // namespace virep::testing
