// The library's version, as in the statistics JSON's "hrad_version". The one place it is written:
// CMakeLists.txt reads it from here.
#pragma once

#define HRAD_VERSION_MAJOR 0
#define HRAD_VERSION_MINOR 1
#define HRAD_VERSION_PATCH 0

#define HRAD_STRINGIFY_(x) #x
#define HRAD_STRINGIFY(x) HRAD_STRINGIFY_(x)

namespace hrad {
/// "MAJOR.MINOR.PATCH".
inline constexpr const char* version_string = HRAD_STRINGIFY(HRAD_VERSION_MAJOR) "." HRAD_STRINGIFY(
    HRAD_VERSION_MINOR) "." HRAD_STRINGIFY(HRAD_VERSION_PATCH);
}  // namespace hrad
