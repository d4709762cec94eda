// A deliberately planted defect, built only in the sanitizer build, to test
// the test setup: the sanitizers must stop the program at the first report
// (-fno-sanitize-recover=all), so a test that hits undefined behaviour fails
// instead of passing with a report on stderr.
//
//   planted ub     signed integer overflow (UndefinedBehaviorSanitizer)
//   planted heap   a read past the end of a heap block (AddressSanitizer)
//
// Prints "planted: not stopped" and exits 0 if the sanitizer let it run on.
#include <cstdio>
#include <cstring>
#include <limits>
#include <vector>

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  // Values from the command line, so that the compiler cannot fold them.
  volatile int big = std::numeric_limits<int>::max() - 1 + argc / 2;
  if (std::strcmp(argv[1], "ub") == 0) {
    const int overflowed = big + argc;  // INT_MAX + 2: undefined
    std::printf("planted: %d\n", overflowed);
  } else if (std::strcmp(argv[1], "heap") == 0) {
    std::vector<int> v(static_cast<size_t>(argc));
    std::printf("planted: %d\n", v.data()[argc + 1]);  // past the end
  } else {
    return 2;
  }
  std::printf("planted: not stopped\n");
  return 0;
}
