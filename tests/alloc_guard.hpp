#pragma once
// Heap-allocation counter for "does not allocate" tests (NoAlloc).
//
// Include this header in exactly ONE translation unit of a test executable (the test's .cpp): it defines
// (except under AddressSanitizer, see below)
// replacements of the global operator new/delete and, on glibc, of malloc/calloc/realloc/free and the aligned
// variants. Eigen allocates with malloc, not operator new, so both must be counted; operator new forwards to
// malloc and is counted there once. The replacements are visible to every shared library of the process,
// including librclrc.
//
//   {
//     rclrc::test::AllocGuard guard;   // arms counting
//     code_under_test();
//     EXPECT_EQ(guard.count(), 0);
//   }                                  // disarms
#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

namespace rclrc::test {

inline std::atomic<long>& allocCounter() {
  static std::atomic<long> counter{0};
  return counter;
}
inline std::atomic<int>& allocArmed() {
  static std::atomic<int> armed{0};
  return armed;
}
inline void noteAllocation() {
  if (allocArmed().load(std::memory_order_relaxed) > 0)
    allocCounter().fetch_add(1, std::memory_order_relaxed);
}

/// Counts heap allocations (any thread) while alive. Not nestable with itself in a meaningful way: the count
/// is global; count() returns allocations since this guard was created.
class AllocGuard {
 public:
  AllocGuard() : start_(allocCounter().load()) { allocArmed().fetch_add(1); }
  ~AllocGuard() { allocArmed().fetch_sub(1); }
  AllocGuard(const AllocGuard&) = delete;
  AllocGuard& operator=(const AllocGuard&) = delete;
  long count() const { return allocCounter().load() - start_; }

 private:
  long start_;
};

}  // namespace rclrc::test

#if defined(__SANITIZE_ADDRESS__)
// Under AddressSanitizer the allocator must stay ASan's (replacing malloc would hide every heap error), so
// allocations are counted through its hook instead; it sees malloc, operator new and the aligned variants.
// Declared here: GCC 12 on Debian does not ship <sanitizer/allocator_interface.h>; libasan defines it.
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, std::size_t),
                                                         void (*free_hook)(const volatile void*));
namespace rclrc::test::detail {
inline void asanMallocHook(const volatile void*, std::size_t) { noteAllocation(); }
inline void asanFreeHook(const volatile void*) {}
static const int kAsanHooksInstalled = __sanitizer_install_malloc_and_free_hooks(asanMallocHook, asanFreeHook);
}  // namespace rclrc::test::detail
#else
#if defined(__GLIBC__)
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t size) noexcept {
  rclrc::test::noteAllocation();
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) noexcept {
  rclrc::test::noteAllocation();
  return __libc_calloc(count, size);
}
void* realloc(void* p, std::size_t size) noexcept {
  rclrc::test::noteAllocation();
  return __libc_realloc(p, size);
}
void* memalign(std::size_t alignment, std::size_t size) noexcept {
  rclrc::test::noteAllocation();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) noexcept {
  rclrc::test::noteAllocation();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) noexcept {
  rclrc::test::noteAllocation();
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return 12;  // ENOMEM
  *out = p;
  return 0;
}
void free(void* p) noexcept {
  __libc_free(p);
}
}
#define RCLRC_ALLOC_GUARD_MALLOC_COUNTED 1
#endif

namespace rclrc::test::detail {
inline void* countedNew(std::size_t size) {
#if !defined(RCLRC_ALLOC_GUARD_MALLOC_COUNTED)
  noteAllocation();
#endif
  void* p = std::malloc(size == 0 ? 1 : size);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
inline void* countedAlignedNew(std::size_t size, std::align_val_t alignment) {
  const std::size_t a = static_cast<std::size_t>(alignment);
  const std::size_t rounded = ((size == 0 ? 1 : size) + a - 1) / a * a;
#if !defined(RCLRC_ALLOC_GUARD_MALLOC_COUNTED)
  noteAllocation();
#endif
  void* p = std::aligned_alloc(a, rounded);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
}  // namespace rclrc::test::detail

void* operator new(std::size_t size) {
  return rclrc::test::detail::countedNew(size);
}
void* operator new[](std::size_t size) {
  return rclrc::test::detail::countedNew(size);
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return rclrc::test::detail::countedNew(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return rclrc::test::detail::countedNew(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new(std::size_t size, std::align_val_t a) {
  return rclrc::test::detail::countedAlignedNew(size, a);
}
void* operator new[](std::size_t size, std::align_val_t a) {
  return rclrc::test::detail::countedAlignedNew(size, a);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete(void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}
void operator delete[](void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}
#endif  // __SANITIZE_ADDRESS__
