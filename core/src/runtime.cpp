#include "dgkit/core/runtime.hpp"

#include <malloc.h>

namespace dgkit {

void keep_freed_memory() {
  mallopt(M_MMAP_MAX, 0);
  mallopt(M_TRIM_THRESHOLD, -1);
}

}  // namespace dgkit
