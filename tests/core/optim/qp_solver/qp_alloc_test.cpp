// Repeated solves of one size must not touch the heap (the operational-space controller solves
// one QP per 2 kHz tick). This binary interposes malloc & co. (glibc's __libc_* entry points)
// and counts calls while a flag is set; Eigen allocates through malloc, operator new too.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <functional>

#include "qp_test_problems.h"
#include "romopt/optim/qp_goldfarb_idnani.h"

extern "C" {
void* __libc_malloc(size_t);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void* __libc_memalign(size_t, size_t);
void __libc_free(void*);
}

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
inline void count() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
}
}  // namespace

extern "C" {
void* malloc(size_t n) {
  count();
  return __libc_malloc(n);
}
void* calloc(size_t a, size_t b) {
  count();
  return __libc_calloc(a, b);
}
void* realloc(void* p, size_t n) {
  count();
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
int posix_memalign(void** out, size_t align, size_t n) {
  count();
  void* p = __libc_memalign(align, n);
  if (!p) return 12;  // ENOMEM
  *out = p;
  return 0;
}
void* aligned_alloc(size_t align, size_t n) {
  count();
  return __libc_memalign(align, n);
}
void* memalign(size_t align, size_t n) {
  count();
  return __libc_memalign(align, n);
}
}

namespace romopt::optim {
namespace {

long allocations_during(const std::function<void()>& f) {
  g_allocations = 0;
  g_counting = true;
  f();
  g_counting = false;
  return g_allocations.load();
}

TEST(QpAllocation, CounterSeesEigenAndNew) {
  EXPECT_GT(allocations_during([] { Eigen::VectorXd v(1000); v.setZero(); }), 0);
  EXPECT_GT(allocations_during([] { delete new std::vector<int>(100); }), 0);
}

TEST(QpAllocation, RepeatedSolvesOfOneSizeDoNotAllocate) {
  GoldfarbIdnaniQp solver;
  QpProblem p = testing::random_qp({50, 20, 30, true, 5});
  QpResult r;
  QpWarmStart ws;
  solver.solve_into(p, nullptr, r);  // sizes workspace and result
  ASSERT_EQ(r.status, QpStatus::kSolved) << r.message;
  ws.assign(r);
  QpProblem p2 = p;
  for (int tick = 0; tick < 20; ++tick) {
    // Change data in place as a controller would (g, b, a row, and H every other tick).
    p2.g = p.g * (1.0 + 0.01 * tick);
    p2.b_eq = p.b_eq.array() + 1e-3 * tick;
    if (tick % 2) p2.H(3, 3) = p.H(3, 3) + 0.01 * tick;
    long n_cold = allocations_during([&] { solver.solve_into(p2, nullptr, r); });
    ASSERT_EQ(r.status, QpStatus::kSolved) << r.message;
    long n_warm = allocations_during([&] {
      solver.solve_into(p2, &ws, r);
      ws.assign(r);
    });
    ASSERT_EQ(r.status, QpStatus::kSolved) << r.message;
    EXPECT_EQ(n_cold, 0) << "tick " << tick;
    EXPECT_EQ(n_warm, 0) << "tick " << tick;
  }
}

}  // namespace
}  // namespace romopt::optim
