// A plugin's own conformance program, as `imrl new` writes it, with the plugin library's path
// given on the command line instead of compiled in.
#include <imrl/conformance/gtest.hpp>

#include <cstdio>

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s PLUGIN_LIBRARY\n", argv[0]);
    return 2;
  }
  imrl::conformance::register_tests(argv[1]);
  return RUN_ALL_TESTS();
}
