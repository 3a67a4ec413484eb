// Always-on checks for programmer errors (broken invariants, misuse of an API), in the manner of
// pbrt-v4's CHECK_* macros: a failed check prints the expression, its operands and where it failed,
// then aborts. Bad *input* (files, user values) never reaches these: it raises hrad::InputError.
//
// Redefinable: define HRAD_CHECK_FAIL(file, line, message) before including any hrad header to
// do something else (throw, log and abort, break into a debugger). It must not return.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

namespace hrad::detail {

[[noreturn]] inline void check_fail_default(const char* file, int line, const std::string& message) {
  std::fprintf(stderr, "hrad: %s:%d: %s\n", file, line, message.c_str());
  std::fflush(stderr);
  std::abort();
}

template <class A, class B>
std::string check_op_message(const char* expr_a, const char* op, const char* expr_b, const A& a,
                             const B& b) {
  std::ostringstream out;
  out << "check failed: " << expr_a << ' ' << op << ' ' << expr_b << " with " << expr_a << " = "
      << a << ", " << expr_b << " = " << b;
  return out.str();
}

}  // namespace hrad::detail

#ifndef HRAD_CHECK_FAIL
#define HRAD_CHECK_FAIL(file, line, message) ::hrad::detail::check_fail_default(file, line, message)
#endif

/// HRAD_CHECK(cond): aborts with the condition's text when it is false.
#define HRAD_CHECK(cond)                                                         \
  do {                                                                           \
    if (!(cond)) HRAD_CHECK_FAIL(__FILE__, __LINE__, "check failed: " #cond);    \
  } while (false)

/// HRAD_CHECK_MSG(cond, msg): as HRAD_CHECK, with a message (anything streamable into a string).
#define HRAD_CHECK_MSG(cond, msg)                                                         \
  do {                                                                                    \
    if (!(cond)) {                                                                        \
      std::ostringstream hrad_check_out_;                                                 \
      hrad_check_out_ << "check failed: " #cond ": " << msg;                              \
      HRAD_CHECK_FAIL(__FILE__, __LINE__, hrad_check_out_.str());                         \
    }                                                                                     \
  } while (false)

#define HRAD_CHECK_OP_(a, op, b)                                                                  \
  do {                                                                                            \
    const auto& hrad_check_a_ = (a);                                                              \
    const auto& hrad_check_b_ = (b);                                                              \
    if (!(hrad_check_a_ op hrad_check_b_))                                                        \
      HRAD_CHECK_FAIL(__FILE__, __LINE__,                                                         \
                      ::hrad::detail::check_op_message(#a, #op, #b, hrad_check_a_, hrad_check_b_)); \
  } while (false)

/// Comparisons that print both operands when they fail.
#define HRAD_CHECK_EQ(a, b) HRAD_CHECK_OP_(a, ==, b)
#define HRAD_CHECK_NE(a, b) HRAD_CHECK_OP_(a, !=, b)
#define HRAD_CHECK_LT(a, b) HRAD_CHECK_OP_(a, <, b)
#define HRAD_CHECK_LE(a, b) HRAD_CHECK_OP_(a, <=, b)
#define HRAD_CHECK_GT(a, b) HRAD_CHECK_OP_(a, >, b)
#define HRAD_CHECK_GE(a, b) HRAD_CHECK_OP_(a, >=, b)
