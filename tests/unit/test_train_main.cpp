#include <gtest/gtest.h>

#include "dgkit/train/train.hpp"

int main(int argc, char** argv) {
  dgkit::train::init_runtime(2);  // malloc settings + threads before any tensor exists
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
