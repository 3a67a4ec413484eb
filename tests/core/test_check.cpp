// HRAD_CHECK is redefinable: here a failed check throws, so the test can read its message and see
// the expression and both operands in it.
#include <stdexcept>
#include <string>

#define HRAD_CHECK_FAIL(file, line, message) throw std::logic_error(message)
#include "hrad/core/check.hpp"

#include <catch2/catch.hpp>

TEST_CASE("a failed check prints its expression and operands", "[check]") {
  const int count = 3, limit = 2;
  try {
    HRAD_CHECK_LE(count, limit);
    FAIL("HRAD_CHECK_LE(3, 2) did not fail");
  } catch (const std::logic_error& e) {
    const std::string m = e.what();
    CAPTURE(m);
    CHECK(m.find("count <= limit") != std::string::npos);
    CHECK(m.find("count = 3") != std::string::npos);
    CHECK(m.find("limit = 2") != std::string::npos);
  }
  CHECK_NOTHROW([&] { HRAD_CHECK_LE(limit, count); }());
  CHECK_THROWS_WITH([] { HRAD_CHECK(1 + 1 == 3); }(), Catch::Contains("1 + 1 == 3"));
  CHECK_THROWS_WITH([] { HRAD_CHECK_MSG(false, "value " << 42); }(), Catch::Contains("value 42"));
}
