// Counting hooks for exo::alloc_guard. Only linked into test executables.
//
// The armed flag is thread-local with the initial-exec TLS model: this library is linked into
// the executable, so reading the flag never calls __tls_get_addr (which may itself allocate).
#include "exo/core/alloc_guard.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
__attribute__((tls_model("initial-exec"))) thread_local bool t_armed = false;
std::atomic<std::uint64_t> g_count{0};
std::atomic<std::size_t> g_first_size{0};

inline void note(std::size_t size) noexcept {
  if (t_armed) {
    if (g_count.fetch_add(1, std::memory_order_relaxed) == 0) {
      g_first_size.store(size, std::memory_order_relaxed);
    }
  }
}
}  // namespace

namespace exo::alloc_guard {
void arm() noexcept { t_armed = true; }
void disarm() noexcept { t_armed = false; }
std::uint64_t count() noexcept { return g_count.load(std::memory_order_relaxed); }
std::size_t first_size() noexcept { return g_first_size.load(std::memory_order_relaxed); }
void reset() noexcept {
  g_count.store(0, std::memory_order_relaxed);
  g_first_size.store(0, std::memory_order_relaxed);
}
bool installed() noexcept { return true; }
#ifdef EXO_SANITIZER_BUILD
bool malloc_hooked() noexcept { return false; }
#else
bool malloc_hooked() noexcept { return true; }
#endif
}  // namespace exo::alloc_guard

#ifndef EXO_SANITIZER_BUILD
// glibc exports its allocator under these names, so the hooks can forward to it.
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t n) {
  note(n);
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t m) {
  note(n * m);
  return __libc_calloc(n, m);
}
void* realloc(void* p, std::size_t n) {
  note(n);
  return __libc_realloc(p, n);
}
void free(void* p) {
  if (p != nullptr) note(0);
  __libc_free(p);
}
}
// With malloc hooked, operator new reaches malloc and is counted there; count new/delete
// themselves only in sanitizer builds, where malloc is not ours.
#define EXO_NOTE_NEW(n) (void)(n)
#define EXO_NOTE_DELETE() ((void)0)
#else
#define EXO_NOTE_NEW(n) note(n)
#define EXO_NOTE_DELETE() note(0)
#endif

void* operator new(std::size_t n) {
  EXO_NOTE_NEW(n);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  EXO_NOTE_NEW(n);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  EXO_NOTE_NEW(n);
  return std::malloc(n == 0 ? 1 : n);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  EXO_NOTE_NEW(n);
  return std::malloc(n == 0 ? 1 : n);
}
void* operator new(std::size_t n, std::align_val_t a) {
  EXO_NOTE_NEW(n);
  const auto al = static_cast<std::size_t>(a);
  if (void* p = std::aligned_alloc(al, ((n + al - 1) / al) * al)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) { return ::operator new(n, a); }
void operator delete(void* p) noexcept {
  if (p != nullptr) EXO_NOTE_DELETE();
  std::free(p);
}
void operator delete[](void* p) noexcept { ::operator delete(p); }
void operator delete(void* p, std::size_t) noexcept { ::operator delete(p); }
void operator delete[](void* p, std::size_t) noexcept { ::operator delete(p); }
void operator delete(void* p, std::align_val_t) noexcept { ::operator delete(p); }
void operator delete[](void* p, std::align_val_t) noexcept { ::operator delete(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { ::operator delete(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { ::operator delete(p); }
