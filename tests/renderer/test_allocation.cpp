// No heap allocation per ray on the render's hot path.
//
// This file replaces the global operator new of the renderer test binary with a counting one
// (malloc underneath; the other forms of new and delete fall back to these two). A render of
// 96×96 pixels and one of 32×32 of the same scene (same integrator set-up, exact shadows,
// closed form, one thread) may differ in allocations only by what grows with the image
// itself (the frame, per-tile bookkeeping), not by anything per ray or per block: 8192 more
// camera rays, 512 more 4×4 blocks.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "haze/renderer/render.hpp"

// Under AddressSanitizer (tools/sanitize) the replacement is left out: ASan's own operator new
// serves part of the allocations and would see them freed by this free(); the check runs in
// the plain suite.
#if defined(__SANITIZE_ADDRESS__)
#define HAZE_COUNT_ALLOCATIONS 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define HAZE_COUNT_ALLOCATIONS 0
#endif
#endif
#ifndef HAZE_COUNT_ALLOCATIONS
#define HAZE_COUNT_ALLOCATIONS 1
#endif

namespace {
std::atomic<long long> g_allocations{0};
}  // namespace

#if HAZE_COUNT_ALLOCATIONS
void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#endif

namespace {

using namespace haze::renderer;

long long allocations_of_render(int size) {
  Scene scene = parse_scene(R"(
[camera]
position = [0, 1.5, 7]
look_at = [0, 1, 0]
[medium]
sigma_s = [0.05, 0.08, 0.12]
sigma_a = 0.02
phase = "rayleigh"
[[light]]
position = [-1, 3, 0.5]
intensity = 20
[[light]]
position = [1.5, 2.5, -1]
axis = [0, -1, 0]
intensity = [10, 12, 14]
distribution = {spot = 4}
[[object]]
shape = "box"
size = [1, 0.2, 1]
translate = [0, 2, 0]
[[object]]
shape = "sphere"
radius = 0.5
translate = [0.8, 1.2, 0]
[[object]]
shape = "plane"
size = 20
)",
                              "allocation.toml", ".");
  scene.camera.width = scene.camera.height = size;
  RenderOptions opt;
  opt.threads = 1;
  const long long before = g_allocations.load();
  const Frame f = render(scene, opt);
  const long long count = g_allocations.load() - before;
  EXPECT_TRUE(f.complete());
  return count;
}

TEST(Allocation, NoHeapAllocationPerRay) {
  if (!HAZE_COUNT_ALLOCATIONS) GTEST_SKIP() << "operator new is not replaced under AddressSanitizer";
  allocations_of_render(16);  // first-use caches (tables, thread-local buffers)
  const long long small = allocations_of_render(32), large = allocations_of_render(96);
  std::printf("allocations: %lld for 32x32, %lld for 96x96 (8192 more camera rays)\n", small, large);
  EXPECT_LT(large - small, 100);
}

}  // namespace
