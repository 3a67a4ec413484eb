// The command line every benchmark with a quick mode shares: [--quick] [--out FILE].
#pragma once

#include <cstdio>
#include <cstring>
#include <string>

namespace bench {

struct Options {
  bool quick = false;
  std::string out;  ///< the CSV to write
  bool ok = true;   ///< false after a usage error (printed)
};

inline Options parse_options(int argc, char** argv, std::string default_out) {
  Options o;
  o.out = std::move(default_out);
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--quick") == 0) {
      o.quick = true;
    } else if (std::strcmp(argv[i], "--out") == 0 && i + 1 < argc) {
      o.out = argv[++i];
    } else {
      std::fprintf(stderr, "usage: %s [--quick] [--out FILE]\n", argv[0]);
      o.ok = false;
    }
  }
  return o;
}

}  // namespace bench
