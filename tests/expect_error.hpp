#pragma once
#include <gtest/gtest.h>

#include <string>

#include "core/error.hpp"

// f() must throw sh::Error whose message contains `needle`.
inline void expect_error(const auto& f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no error; expected one naming '" << needle << "'";
  } catch (const sh::Error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}
