#include "exo/core/rt_setup.hpp"

#include <fcntl.h>
#include <malloc.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>

namespace exo::core {
namespace {

RtStepResult refused(std::string step, int err, std::string note = {}) {
  RtStepResult r;
  r.step = std::move(step);
  r.status = RtStepStatus::refused;
  r.error = err;
  r.note = note.empty() ? std::string(std::strerror(err)) : std::move(note);
  return r;
}
RtStepResult ok(std::string step) {
  RtStepResult r;
  r.step = std::move(step);
  return r;
}
RtStepResult skipped(std::string step, std::string note, bool degrading) {
  RtStepResult r;
  r.step = std::move(step);
  r.status = RtStepStatus::skipped;
  r.note = std::move(note);
  r.degrading = degrading;
  return r;
}

// Touches `bytes` of stack below the caller so those pages are mapped (and, after mlockall,
// locked) before the first tick instead of faulting in during one.
constexpr std::size_t kMaxPrefault = 1024 * 1024;
[[gnu::noinline]] void touch_stack(std::size_t bytes) {
  volatile unsigned char buf[kMaxPrefault];
  for (std::size_t i = 0; i < bytes && i < kMaxPrefault; i += 4096) buf[i] = 0;
  // Keeps the (otherwise dead) stores: the compiler must assume the buffer is read.
  asm volatile("" : : "r"(&buf[0]) : "memory");
}

}  // namespace

RtStepResult set_fifo_priority(int priority) {
  if (priority <= 0) return skipped("SCHED_FIFO", "priority 0 requested (SCHED_OTHER)", false);
  const std::string step = "SCHED_FIFO " + std::to_string(priority);
  sched_param sp{};
  sp.sched_priority = priority;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
  return rc == 0 ? ok(step) : refused(step, rc);
}

RtStepResult set_affinity(int cpu) {
  if (cpu < 0) return skipped("affinity", "no CPU requested", false);
  const std::string step = "affinity cpu " + std::to_string(cpu);
  if (cpu >= CPU_SETSIZE) return refused(step, EINVAL);
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(static_cast<std::size_t>(cpu), &set);
  const int rc = pthread_setaffinity_np(pthread_self(), sizeof set, &set);
  return rc == 0 ? ok(step) : refused(step, rc);
}

RtStepResult prefault_stack(std::size_t bytes) {
  if (bytes == 0) return skipped("stack prefault", "0 bytes requested", false);
  touch_stack(bytes);
  return ok("stack prefault " + std::to_string(bytes / 1024) + " KiB");
}

RtStepResult lock_memory(bool& locked) {
  locked = false;
#if defined(EXO_SANITIZER_BUILD)
  return skipped("mlockall", "skipped (sanitizer build)", true);
#else
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) return refused("mlockall", errno);
  locked = true;
  // Keep freed memory in the process and never satisfy malloc with a fresh mmap, so a locked
  // heap stays locked (the usual RT recipe; glibc specific).
  mallopt(M_TRIM_THRESHOLD, -1);
  mallopt(M_MMAP_MAX, 0);
  return ok("mlockall");
#endif
}

RtStepResult hold_dma_latency(const char* path, int& fd) {
  fd = -1;
  const std::string step = std::string("cpu_dma_latency 0 (") + path + ")";
  const int f = ::open(path, O_RDWR | O_CLOEXEC);
  if (f < 0) return refused(step, errno);
  const std::int32_t zero = 0;
  if (::write(f, &zero, sizeof zero) != static_cast<ssize_t>(sizeof zero)) {
    const int e = errno;
    ::close(f);
    return refused(step, e);
  }
  fd = f;  // the request holds only while the file stays open
  return ok(step);
}

bool RtSetupReport::degraded() const noexcept {
  for (const auto& s : steps) {
    if (s.degrades()) return true;
  }
  return false;
}

std::string RtSetupReport::reasons() const {
  std::string out;
  for (const auto& s : steps) {
    if (!s.degrades()) continue;
    if (!out.empty()) out += "; ";
    out += s.step;
    out += s.status == RtStepStatus::refused ? " refused (" + s.note + ")" : " " + s.note;
  }
  return out;
}

std::string RtSetupReport::warning_line() const {
  return degraded() ? "RT degraded: " + reasons() : std::string();
}

RtSetup::RtSetup(const RtSetupRequest& req) {
  // Order: lock first so the prefaulted stack pages are locked too.
  if (req.lock_memory) {
    report_.steps.push_back(lock_memory(locked_));
  }
  report_.steps.push_back(prefault_stack(req.prefault_stack_bytes));
  report_.steps.push_back(set_affinity(req.cpu));
  report_.steps.push_back(set_fifo_priority(req.priority));
  if (req.dma_latency) report_.steps.push_back(hold_dma_latency(req.dma_latency_path, dma_fd_));
}

RtSetup::~RtSetup() {
  if (dma_fd_ >= 0) ::close(dma_fd_);
  if (locked_) munlockall();
}

}  // namespace exo::core
