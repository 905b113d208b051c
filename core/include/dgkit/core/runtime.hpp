#pragma once
// Process-wide settings a tool makes once at start-up, before any work.

namespace dgkit {

// Keeps freed heap memory in the process (glibc: no mmap for large blocks, no trimming), so a
// buffer freed and allocated again costs no page faults. Page faults cost ~14 µs each on the
// VMs dgkit runs on (TOOLCHAIN.md), which made large-array work (Umeyama on 100 k poses,
// tensor steps) several times slower. The memory high-water mark is kept for the process's
// life: call it in tools whose peak is their working set (dgalign, dgtrain), not in libraries.
void keep_freed_memory();

}  // namespace dgkit
