// The start-up memory report against what operator new handed out: a part of the ledger
// holds the bytes its objects keep, within malloc's own headers.
#include <gtest/gtest.h>
#include <malloc.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include "core/error.hpp"
#include "core/memory_ledger.hpp"
#include "pipeline/hand_pipeline.hpp"
#include "quarter_rig.hpp"

namespace {
std::atomic<long long> live_bytes{0}, live_blocks{0};

void* counted(void* p) {
  if (!p) throw std::bad_alloc();
  live_bytes += static_cast<long long>(malloc_usable_size(p));
  ++live_blocks;
  return p;
}
void uncounted(void* p) noexcept {
  if (!p) return;
  live_bytes -= static_cast<long long>(malloc_usable_size(p));
  --live_blocks;
  std::free(p);
}
}  // namespace

// The replacements pair new with malloc and delete with free by design.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

void* operator new(std::size_t n) {
  return counted(std::malloc(n ? n : 1));
}
void* operator new[](std::size_t n) {
  return operator new(n);
}
void* operator new(std::size_t n, std::align_val_t a) {
  const auto align = static_cast<std::size_t>(a);
  return counted(std::aligned_alloc(align, (n + align - 1) & ~(align - 1)));
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return operator new(n, a);
}
void operator delete(void* p) noexcept {
  uncounted(p);
}
void operator delete[](void* p) noexcept {
  uncounted(p);
}
void operator delete(void* p, std::size_t) noexcept {
  uncounted(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  uncounted(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  uncounted(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  uncounted(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  uncounted(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  uncounted(p);
}

namespace {

// The sanitizers bring their own allocator, which glibc's mallinfo2 does not see.
bool glibc_malloc() {
#if defined(__SANITIZE_ADDRESS__)
  return false;
#else
  return true;
#endif
}

// A part's bytes against what its objects hold: apart by at most malloc's headers (16
// bytes a block) and the page rounding of a few mmapped blocks.
void expect_part_holds(std::size_t part, long long held, long long blocks) {
  const long long slack = 16 * blocks + 16 * 4096;
  EXPECT_NEAR(static_cast<double>(part), static_cast<double>(held), static_cast<double>(slack))
      << "held " << held << " in " << blocks << " blocks";
}

TEST(MemoryLedger, APartIsWhatItKeeps) {
  if (!glibc_malloc()) GTEST_SKIP() << "mallinfo2 does not see the sanitizer's allocator";
  sh::MemoryLedger ledger;
  const long long bytes0 = live_bytes, blocks0 = live_blocks;
  ledger.begin("kept");
  std::vector<char> kept(3 << 20);
  std::vector<char>(1 << 20).swap(kept);  // made and freed within the part: not kept
  ledger.end();
  expect_part_holds(ledger.parts().at(0).bytes, live_bytes - bytes0, live_blocks - blocks0);
  EXPECT_GE(ledger.parts()[0].bytes, std::size_t{1} << 20);
  EXPECT_LT(ledger.parts()[0].bytes, std::size_t{2} << 20);
}

// The report's pipeline figure is the heap the pipeline holds.
TEST(MemoryLedger, APipelinesPartIsTheHeapItHolds) {
  if (!glibc_malloc()) GTEST_SKIP() << "mallinfo2 does not see the sanitizer's allocator";
  sh::MemoryLedger ledger;
  sh::StereoConfig c;
  c.width = 160;
  c.height = 120;
  c.num_disparities = 144;
  const long long bytes0 = live_bytes, blocks0 = live_blocks;
  ledger.begin("pipeline");
  sh::HandPipeline pipeline(sh::test::quarter_rig(), c, sh::StereoKind::constrained, sh::SkinModel::generic(), {});
  ledger.end();
  const long long held = live_bytes - bytes0;
  EXPECT_GT(held, 1 << 20);
  expect_part_holds(ledger.parts().at(0).bytes, held, live_blocks - blocks0);
}

TEST(MemoryLedger, ReportsEveryPartAndEnforcesTheLimit) {
  sh::MemoryLedger ledger;
  ledger.add("camera buffers", 3 << 20);
  ledger.add("link", 512 << 10);
  EXPECT_EQ(ledger.total(), std::size_t{7} << 19);
  std::FILE* out = std::tmpfile();
  ledger.report(out, 0);
  ledger.report(out, 4 << 20);
  std::rewind(out);
  char line[256] = {};
  ASSERT_NE(std::fgets(line, sizeof line, out), nullptr);
  EXPECT_STREQ(line, "memory: camera buffers 3.0 MiB, link 512 KiB, total 3.5 MiB\n");
  std::fclose(out);
  try {
    ledger.report(std::tmpfile(), 3 << 20);
    ADD_FAILURE() << "no error over the limit";
  } catch (const sh::Error& e) {
    EXPECT_STREQ(e.what(), "start-up memory 3.5 MiB is over the board's limit of 3.0 MiB (--memory-limit)");
  }
}

}  // namespace
