// Test main of the property suites: a fixed default RapidCheck seed so ctest
// runs are reproducible (override with RC_PARAMS, e.g.
//   RC_PARAMS="seed=42 max_success=5000" ctest -L properties
// ), printed up front.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>

int main(int argc, char** argv) {
  const char* rc = std::getenv("RC_PARAMS");
  if (!rc || !*rc) {
    setenv("RC_PARAMS", "seed=20240601 max_success=100", 1);
    rc = std::getenv("RC_PARAMS");
  }
  std::printf("RC_PARAMS=\"%s\"  (set RC_PARAMS to reproduce or run deeper)\n", rc);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
