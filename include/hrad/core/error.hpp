// The exceptions hrad throws. Programmer errors are HRAD_CHECK failures (core/check.hpp) and
// numerical outcomes are returned statuses; exceptions are for bad input and failed IO only.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>

namespace hrad {

/// Base of every exception hrad throws: the message is complete and meant for the user.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

/// Bad input: a file, an array or a value from the user that hrad cannot use. `source()` names
/// where it came from (a file path, or a description such as "SceneBuilder mesh 'floor'"), and
/// what() reads "SOURCE: DETAIL".
class InputError : public Error {
 public:
  InputError(std::string source, const std::string& detail)
      : Error(source.empty() ? detail : source + ": " + detail),
        source_(std::move(source)),
        detail_(detail) {}
  const std::string& source() const noexcept { return source_; }
  const std::string& detail() const noexcept { return detail_; }

 private:
  std::string source_;
  std::string detail_;
};

}  // namespace hrad
