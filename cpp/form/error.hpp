#pragma once
#include <stdexcept>
#include <string>

namespace form {

// Every error the library reports is a form::Error (bad input, bad config).
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace form
