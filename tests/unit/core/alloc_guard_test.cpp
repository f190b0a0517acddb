#include "exo/core/alloc_guard.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <thread>
#include <vector>

namespace ag = exo::alloc_guard;
std::unique_ptr<int> g_sink;  // NOLINT: test sink

TEST(AllocGuard, IsInstalled) { ASSERT_TRUE(ag::installed()); }

TEST(AllocGuard, CountsNewAndDeleteOnArmedThread) {
  ag::reset();
  {
    ag::Scope armed;
    // Through a global so the compiler cannot elide the new/delete pair.
    g_sink = std::make_unique<int>(42);
    g_sink.reset();
  }
  EXPECT_GE(ag::count(), 2u);  // one new, one delete
  EXPECT_EQ(ag::first_size(), sizeof(int));
}

TEST(AllocGuard, CountsVectorGrowth) {
  std::vector<double> v;
  ag::reset();
  {
    ag::Scope armed;
    v.push_back(1.0);
  }
  EXPECT_GE(ag::count(), 1u);
}

TEST(AllocGuard, CountsMallocWhenHooked) {
  if (!ag::malloc_hooked()) GTEST_SKIP() << "sanitizer build: the sanitizer runtime owns malloc";
  ag::reset();
  {
    ag::Scope armed;
    void* volatile p = std::malloc(16);
    std::free(p);
  }
  EXPECT_EQ(ag::count(), 2u);
}

TEST(AllocGuard, IgnoresOtherThreadsAndDisarmedCode) {
  ag::reset();
  auto before = std::make_unique<int>(1);  // not armed: not counted
  ag::arm();
  std::thread t([] { auto q = std::make_unique<int>(2); });  // thread start allocates: counted
  ag::disarm();
  t.join();
  const auto after_start = ag::count();
  ag::reset();
  std::thread t2([] { auto q = std::make_unique<int>(3); });
  t2.join();
  EXPECT_EQ(ag::count(), 0u);
  EXPECT_GE(after_start, 1u);
}

TEST(AllocGuard, ZeroForAllocationFreeCode) {
  double acc = 0.0;
  ag::reset();
  {
    ag::Scope armed;
    for (int i = 0; i < 100000; ++i) acc += static_cast<double>(i) * 1e-6;
  }
  EXPECT_EQ(ag::count(), 0u);
  EXPECT_GT(acc, 0.0);
}
