#pragma once
// Process-wide settings a tool makes once at start-up, before any work, and memory advice.
#include <algorithm>
#include <cstddef>
#include <iterator>
#include <vector>

namespace dgkit {

// Keeps freed heap memory in the process (glibc: no mmap for large blocks, no trimming), so a
// buffer freed and allocated again costs no page faults. Page faults cost ~14 µs each on the
// VMs dgkit runs on (TOOLCHAIN.md), which made large-array work (Umeyama on 100 k poses,
// tensor steps) several times slower. The memory high-water mark is kept for the process's
// life: call it in tools whose peak is their working set (dgalign, dgtrain), not in libraries.
void keep_freed_memory();

// Marks the memory of [p, p + bytes) for transparent huge pages (Linux; elsewhere nothing): a
// buffer of many megabytes then costs a page fault per 2 MiB instead of per 4 KiB, which on
// these VMs is most of the time of filling it otherwise (dgeval's metrics, the OSM node index).
void advise_huge_pages(const void* p, std::size_t bytes);

// v.reserve(n), the new memory advised for huge pages before it is first written (the elements
// are moved in after the advice, not before as vector::reserve would copy them).
template <typename T>
void reserve_large(std::vector<T>& v, std::size_t n) {
  if (n <= v.capacity()) return;
  std::vector<T> bigger;
  bigger.reserve(n);
  advise_huge_pages(bigger.data(), bigger.capacity() * sizeof(T));
  bigger.insert(bigger.end(), std::make_move_iterator(v.begin()), std::make_move_iterator(v.end()));
  v.swap(bigger);
}

// Room for extra more elements in v, growing as push_back does (doubling) with each new block
// advised as reserve_large's.
template <typename T>
void grow_large(std::vector<T>& v, std::size_t extra) {
  if (v.size() + extra > v.capacity()) reserve_large(v, std::max(2 * v.capacity(), v.size() + extra));
}

}  // namespace dgkit
