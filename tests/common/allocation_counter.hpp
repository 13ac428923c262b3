#pragma once
// Counts the global operator new calls of a test binary, for the tests that prove a path allocates
// nothing once it runs (Drake's LimitMalloc idea, docs/references.md). Include this header in exactly
// one source file of the binary: it replaces that binary's global operator new and delete. Under
// AddressSanitizer, which owns operator new, nothing is replaced and kCountingAllocations is false;
// the tests then skip themselves.
#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <new>

// GCC 12 inlines the replacement operators into new/delete pairs and then warns that free() receives
// a pointer "from operator new" (-Wmismatched-new-delete). Both sides are malloc/free on purpose.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif

#if defined(__SANITIZE_ADDRESS__)
#define FOGBOT_COUNT_ALLOCATIONS 0
#else
#define FOGBOT_COUNT_ALLOCATIONS 1
#endif

namespace fogbot::test {

inline constexpr bool kCountingAllocations = FOGBOT_COUNT_ALLOCATIONS != 0;

inline std::atomic<std::uint64_t>& allocation_count() {
  static std::atomic<std::uint64_t> count{0};
  return count;
}

/// Global operator new calls since the binary started.
inline std::uint64_t allocations() { return allocation_count().load(std::memory_order_relaxed); }

}  // namespace fogbot::test

#if FOGBOT_COUNT_ALLOCATIONS
void* operator new(std::size_t size) {
  fogbot::test::allocation_count().fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#endif
