#include <gtest/gtest.h>

#include "dgkit/train/train.hpp"

int main(int argc, char** argv) {
  // malloc settings and one torch thread before any tensor exists: with more, OpenMP waits
  // spin against a busy machine (a 3 s test took 230 s beside a build).
  dgkit::train::init_runtime(1);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
