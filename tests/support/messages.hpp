// Test helpers for error messages: catch an InputError's text, and check that a message names
// every part it must (key, value, range, file ...).
#pragma once

#include <gtest/gtest.h>

#include <exception>
#include <string>
#include <vector>

#include "wetdem/core/error.hpp"

namespace wetdem::test {

// The message of the InputError `f` throws ("" and a failure if none).
template <class F>
std::string input_error(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not an InputError: " << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no error";
  return "";
}

inline void expect_has(const std::string& text, const std::vector<std::string>& parts) {
  for (const auto& s : parts)
    EXPECT_NE(text.find(s), std::string::npos) << "'" << s << "' not in:\n" << text;
}

}  // namespace wetdem::test
