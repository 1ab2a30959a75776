// Checking that a call refuses its input with std::invalid_argument naming what was wrong.
#pragma once

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace deformable_gf::test {

template <class Call>
void expect_msg(Call&& call, const std::string& what) {
  try {
    call();
    FAIL() << "accepted: " << what;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

}  // namespace deformable_gf::test
