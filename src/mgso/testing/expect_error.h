#pragma once
// Checks for the project's bad-input errors in tests.

#include <functional>
#include <initializer_list>
#include <string>

#include <gtest/gtest.h>

#include "mgso/util/error.h"

namespace mgso::testing {

// Runs `action`, expecting an InputError whose message contains every one of `parts` (the
// file it names, the problem, ...).
inline void ExpectInputError(const std::function<void()>& action,
                             std::initializer_list<std::string> parts) {
  try {
    action();
    ADD_FAILURE() << "no InputError thrown";
  } catch (const InputError& e) {
    const std::string message = e.what();
    for (const std::string& part : parts) {
      EXPECT_NE(message.find(part), std::string::npos)
          << "message '" << message << "' lacks '" << part << "'";
    }
  }
}

}  // namespace mgso::testing
