#pragma once
// A replaced global operator new that counts the allocations made while counting is on, for the
// tests that a hot path allocates nothing. It defines the replacement: include it in exactly one
// translation unit of a test executable. AddressSanitizer replaces operator new itself (a second
// replacement mixes the allocators), so under it nothing is defined and HUDOR_COUNT_ALLOCATIONS
// stays undefined: such tests skip. Eigen allocates through std::malloc, not operator new: pair
// this with EIGEN_RUNTIME_NO_MALLOC.

#if !defined(__SANITIZE_ADDRESS__)
#define HUDOR_COUNT_ALLOCATIONS 1

#include <atomic>
#include <cstdlib>
#include <new>

namespace hudor::test::allocations {
inline std::atomic<bool> counting{false};
inline std::atomic<long> count{0};

/// The operator new calls made while f runs.
template <class F>
long during(F&& f) {
  count = 0;
  counting = true;
  f();
  counting = false;
  return count.load();
}
}  // namespace hudor::test::allocations

// The replacements pair operator new with malloc and delete with free, as required; GCC's
// inliner misreads them as mismatched under the sanitizer build.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t size) {
  if (hudor::test::allocations::counting) ++hudor::test::allocations::count;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop
#endif
