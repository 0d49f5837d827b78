#include "jawsim/base/huge_page_heap.hpp"

#include <malloc.h>
#include <sys/mman.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace jawsim {

void put_heap_on_huge_pages() {
  ::mallopt(M_MMAP_THRESHOLD, 32 << 20);
  ::mallopt(M_TRIM_THRESHOLD, 1 << 30);
  ::mallopt(M_TOP_PAD, 64 << 20);
  void* volatile grow = std::malloc(::mallinfo2().keepcost + (1 << 20));  // volatile: kept
  std::FILE* maps = std::fopen("/proc/self/maps", "r");
  if (maps != nullptr) {
    char line[512];
    while (std::fgets(line, sizeof line, maps) != nullptr) {
      unsigned long begin = 0, end = 0;
      if (std::strstr(line, "[heap]") != nullptr && std::sscanf(line, "%lx-%lx", &begin, &end) == 2)
        ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);  // advice only
    }
    std::fclose(maps);
  }
  std::free(grow);
}

}  // namespace jawsim
