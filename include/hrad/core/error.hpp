// The exceptions hrad throws. Programmer errors are HRAD_CHECK failures (core/check.hpp) and
// numerical outcomes are returned statuses; exceptions are for bad input and failed IO only.
//
// Game engines build without exceptions (-fno-exceptions), and the core and Embree headers work
// there: each error they would throw goes to HRAD_ERROR_FAIL(error) instead, which by default
// prints the message and aborts, and which a user may define, before including any hrad header,
// to log it their way (it must not return). Such a build should check its input first, since a
// bad array then ends the program. The IO and OpenMesh parts need exceptions.
#pragma once

#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <utility>

#if defined(__cpp_exceptions) || defined(__EXCEPTIONS) || defined(_CPPUNWIND)
#define HRAD_EXCEPTIONS 1
#else
#define HRAD_EXCEPTIONS 0
#endif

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

/// Memory ran out (std::bad_alloc) or would pass a limit the user set: what() says what was
/// being built and how large it was; `bytes()` is what the solver held or asked for.
class OutOfMemoryError : public Error {
 public:
  OutOfMemoryError(const std::string& message, std::size_t bytes) : Error(message), bytes_(bytes) {}
  std::size_t bytes() const noexcept { return bytes_; }

 private:
  std::size_t bytes_;
};

namespace detail {

[[noreturn]] inline void error_fail_default(const Error& e) {
  std::fprintf(stderr, "hrad: %s\n", e.what());
  std::fflush(stderr);
  std::abort();
}

}  // namespace detail
}  // namespace hrad

#ifndef HRAD_ERROR_FAIL
#define HRAD_ERROR_FAIL(error) ::hrad::detail::error_fail_default(error)
#endif

namespace hrad::detail {

/// Throws `e`, or without exceptions hands it to HRAD_ERROR_FAIL.
template <class E>
[[noreturn]] void raise(const E& e) {
#if HRAD_EXCEPTIONS
  throw e;
#else
  HRAD_ERROR_FAIL(e);
#endif
}

}  // namespace hrad::detail

/// HRAD_THROW(hrad::InputError(...)): what every core and Embree header uses in place of throw.
#define HRAD_THROW(...) ::hrad::detail::raise(__VA_ARGS__)
