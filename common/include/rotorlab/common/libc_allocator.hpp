#pragma once
// glibc's own allocator entry points, which glibc exports for programs that define malloc and its
// family themselves to count calls (rotorlab-preflight's RT-path guard, the tests' malloc guard)
// and forward to these. Realtime-safety is glibc's malloc's: none.

#include <cstddef>

extern "C" {
void* __libc_malloc(size_t);
void __libc_free(void*);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void* __libc_memalign(size_t, size_t);
}
