// Test helpers for error messages: the text of the Error a call throws ("(no error)" if none),
// and an expectation that a message contains a needle.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "util/error.h"

namespace plenillum {

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace plenillum

#define EXPECT_CONTAINS(text, needle) \
  EXPECT_NE(std::string(text).find(needle), std::string::npos) << "got: " << (text)
