// Test helpers for error messages: catch an error's text (InputError, RunError), and check that a
// message names every part it must (key, value, range, file ...).
#pragma once

#include <gtest/gtest.h>

#include <exception>
#include <string>
#include <utility>
#include <vector>

#include "wetdem/core/error.hpp"

namespace wetdem::test {

// The message of the error of type E that `f` throws ("" and a failure if none, or another type).
template <class E, class F>
std::string error_message(F&& f, const char* what = "the expected error") {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not " << what << ": " << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no error";
  return "";
}

// The message of the InputError `f` throws.
template <class F>
std::string input_error(F&& f) {
  return error_message<InputError>(std::forward<F>(f), "an InputError");
}

inline void expect_has(const std::string& text, const std::vector<std::string>& parts) {
  for (const auto& s : parts)
    EXPECT_NE(text.find(s), std::string::npos) << "'" << s << "' not in:\n" << text;
}

}  // namespace wetdem::test
