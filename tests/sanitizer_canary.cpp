// Built only in a sanitizer build (the asan preset): two bugs that AddressSanitizer and
// UndefinedBehaviorSanitizer must report, so the test suite's run under them is known to be able
// to fail. "overflow" reads one past the end of a heap array; "shift" shifts a 32-bit int by 40.
#include <cstdio>
#include <cstring>
#include <vector>

int main(int argc, char** argv) {
  volatile int k = 40;
  if (argc > 1 && std::strcmp(argv[1], "overflow") == 0) {
    std::vector<int> v(4, 1);
    const int* p = v.data();
    std::printf("%d\n", p[v.size() + (k - 40)]);
  } else if (argc > 1 && std::strcmp(argv[1], "shift") == 0) {
    const int one = 1;
    std::printf("%d\n", one << k);
  }
  return 0;
}
