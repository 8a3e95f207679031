// The start-up memory report against what operator new handed out: a part of the ledger
// holds the bytes its objects keep, within malloc's own headers, and the buffers the
// objects list are what they keep.
#include <gtest/gtest.h>
#include <malloc.h>

#include <array>
#include <atomic>
#include <cstdlib>
#include <mutex>
#include <new>
#include <vector>

#include "core/buffer_list.hpp"
#include "core/error.hpp"
#include "core/memory_ledger.hpp"
#include "fake_camera.hpp"
#include "link/link_writer.hpp"
#include "pipeline/hand_pipeline.hpp"
#include "platform/emulated_source.hpp"
#include "platform/stereo_capture.hpp"
#include "quarter_rig.hpp"
#include "synth/synth_source.hpp"

namespace {
std::atomic<long long> live_bytes{0}, live_blocks{0};

// Blocks glibc maps on their own (from its default mmap threshold) are rounded up to a
// page: the live ones' rounding, kept per block in a table that allocates nothing.
constexpr std::size_t kMappedBlock = 128 << 10;
struct Rounding {
  void* block = nullptr;
  std::size_t bytes = 0;
};
std::mutex rounding_mutex;
std::array<Rounding, 1024> roundings;
long long live_rounding = 0;  // under rounding_mutex

void note_rounding(void* block, std::size_t bytes) {
  std::lock_guard lock(rounding_mutex);
  for (Rounding& r : roundings)
    if (!r.block) {
      r = {block, bytes};
      live_rounding += static_cast<long long>(bytes);
      return;
    }
}
void forget_rounding(void* block) {
  std::lock_guard lock(rounding_mutex);
  for (Rounding& r : roundings)
    if (r.block == block) {
      live_rounding -= static_cast<long long>(r.bytes);
      r = {};
      return;
    }
}

void* counted(void* p, std::size_t requested) {
  if (!p) throw std::bad_alloc();
  const std::size_t usable = malloc_usable_size(p);
  live_bytes += static_cast<long long>(usable);
  ++live_blocks;
  if (usable >= kMappedBlock) note_rounding(p, usable - requested);
  return p;
}
void uncounted(void* p) noexcept {
  if (!p) return;
  const std::size_t usable = malloc_usable_size(p);
  live_bytes -= static_cast<long long>(usable);
  --live_blocks;
  if (usable >= kMappedBlock) forget_rounding(p);
  std::free(p);
}
}  // namespace

// The replacements pair new with malloc and delete with free by design.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

void* operator new(std::size_t n) {
  return counted(std::malloc(n ? n : 1), n);
}
void* operator new[](std::size_t n) {
  return operator new(n);
}
void* operator new(std::size_t n, std::align_val_t a) {
  const auto align = static_cast<std::size_t>(a);
  return counted(std::aligned_alloc(align, (n + align - 1) & ~(align - 1)), n);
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

// What `make` keeps on the heap (counted by operator new, less the object itself, whose
// inline arrays are not buffers, and less the page rounding of mapped blocks) against what
// it lists. Every buffer is inside a counted block, so the list is at most the count. The
// list leaves out the small objects around the buffers (stages held by pointer, workers,
// thread states, small blocks' rounding: 4.4 to 8.4 KiB measured), so 16 KiB are allowed:
// a buffer left out, the smallest of the quarter rig being 19 KiB, fails the second check.
template <typename Make>
void expect_every_buffer_listed(Make make) {
  if (!glibc_malloc()) GTEST_SKIP() << "the sanitizer's allocator rounds its blocks otherwise";
  const long long bytes0 = live_bytes, rounding0 = live_rounding;
  const auto object = make();
  const long long kept = live_bytes - bytes0 - (live_rounding - rounding0) - static_cast<long long>(sizeof(*object));
  const long long unlisted_allowed = 16 << 10;
  sh::BufferList listed;
  object->account(listed);
  const auto total = static_cast<long long>(listed.total());
  EXPECT_GT(total, 0) << "nothing listed";
  EXPECT_LE(total, kept);
  EXPECT_LE(kept - total, unlisted_allowed)
      << "kept " << kept << ", listed " << total << " in " << listed.buffers().size() << " buffers";
}

sh::StereoConfig quarter_stereo(sh::Aggregation aggregation) {
  sh::StereoConfig c;
  c.width = 160;
  c.height = 120;
  c.num_disparities = 144;
  c.aggregation = aggregation;
  c.threads = 2;
  return c;
}

TEST(MemoryLedger, EveryPipelineBufferIsListed) {
  for (const sh::StereoKind kind : {sh::StereoKind::constrained, sh::StereoKind::traditional})
    for (const sh::Aggregation aggregation : {sh::Aggregation::semiglobal, sh::Aggregation::guided}) {
      SCOPED_TRACE(testing::Message() << "kind " << int(kind) << ", aggregation " << int(aggregation));
      expect_every_buffer_listed([&] {
        return std::make_unique<sh::HandPipeline>(sh::test::quarter_rig(), quarter_stereo(aggregation), kind,
                                                  sh::SkinModel::generic(), sh::track::TrackerConfig{});
      });
    }
}

TEST(MemoryLedger, EverySourceCameraAndLinkBufferIsListed) {
  sh::synth::SynthOptions scene;
  scene.rig = sh::test::quarter_rig();
  expect_every_buffer_listed([&] { return std::make_unique<sh::synth::SynthSource>(scene); });
  // The devices' own buffers (the driver's, mapped) are made before the count starts.
  auto side_by_side = std::make_unique<sh::test::FakeCamera>("sbs", 320, 120);
  expect_every_buffer_listed([&] { return std::make_unique<sh::platform::SideBySideSource>(std::move(side_by_side)); });
  auto left = std::make_unique<sh::test::FakeCamera>("left", 160, 120);
  auto right = std::make_unique<sh::test::FakeCamera>("right", 160, 120);
  expect_every_buffer_listed(
      [&] { return std::make_unique<sh::platform::PairedSource>(std::move(left), std::move(right)); });
  sh::platform::EmulatedOptions emulated;
  emulated.loop = 3;
  scene.frames = 3;
  expect_every_buffer_listed([&] { return sh::platform::open_emulated_source(emulated, scene); });
  std::unique_ptr<sh::platform::ByteSink> sink = sh::platform::make_sink("file:/dev/null");
  expect_every_buffer_listed([&] {
    return std::make_unique<sh::link::LinkWriter>(std::move(sink), sh::link::LinkWriterConfig{.measure_latency = true});
  });
}

TEST(MemoryLedger, ReportsEveryPartAndEnforcesTheLimit) {
  sh::MemoryLedger ledger;
  ledger.add("camera buffers", 3 << 20);
  ledger.add("link", 512 << 10);
  ledger.listed("link").add("frame ring", 384 << 10);
  ledger.listed("link").add("latency", 4 << 10);
  EXPECT_EQ(ledger.total(), std::size_t{7} << 19);
  std::FILE* out = std::tmpfile();
  ledger.report(out, 0);
  ledger.report(out, 4 << 20);
  std::rewind(out);
  std::string text(1024, '\0');
  text.resize(std::fread(text.data(), 1, text.size(), out));
  std::fclose(out);
  const std::string listed =
      "memory: link 512 KiB, of which listed 388 KiB:\n"
      "    384 KiB  frame ring\n"
      "      4 KiB  other: 1 buffer under 256 KiB\n";
  EXPECT_EQ(text, "memory: camera buffers 3.0 MiB, link 512 KiB, total 3.5 MiB\n" + listed +
                      "memory: camera buffers 3.0 MiB, link 512 KiB, total 3.5 MiB of the board's 4.0 MiB\n" + listed);
  try {
    ledger.report(std::tmpfile(), 3 << 20);
    ADD_FAILURE() << "no error over the limit";
  } catch (const sh::Error& e) {
    EXPECT_STREQ(e.what(), "start-up memory 3.5 MiB is over the board's limit of 3.0 MiB (--memory-limit)");
  }
}

}  // namespace
