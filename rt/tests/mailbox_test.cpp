// The command mailbox, single-threaded protocol and a two-thread stress (run under TSan by the
// rt_tsan_tests target).
#include "rotorlab/rt/mailbox.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

using rotorlab::rt::Mailbox;

namespace {
struct Request {
  uint64_t id;
  double value[4];
};
struct Reply {
  uint64_t id;
  uint64_t cycle;
};
}  // namespace

TEST(Mailbox, OneRequestInFlight) {
  Mailbox<Request, Reply> box;
  Request in{};
  Reply out{};
  EXPECT_FALSE(box.TryReceive(in));
  EXPECT_TRUE(box.TryPost({7, {1, 2, 3, 4}}));
  EXPECT_FALSE(box.TryPost({8, {}}));  // still in flight
  EXPECT_FALSE(box.TryTakeReply(out));
  ASSERT_TRUE(box.TryReceive(in));
  EXPECT_EQ(in.id, 7u);
  EXPECT_EQ(in.value[3], 4.0);
  EXPECT_FALSE(box.TryReceive(in));  // taken once
  EXPECT_FALSE(box.TryPost({8, {}}));
  box.Reply({7, 1234});
  ASSERT_TRUE(box.TryTakeReply(out));
  EXPECT_EQ(out.cycle, 1234u);
  EXPECT_TRUE(box.TryPost({8, {}}));
}

TEST(Mailbox, TwoThreadsNeverSeeATornRequest) {
  Mailbox<Request, Reply> box;
  std::atomic<bool> stop{false};
  std::atomic<uint64_t> bad{0};
  std::thread rt([&] {
    uint64_t cycle = 0;
    Request r{};
    while (!stop.load(std::memory_order_relaxed)) {
      ++cycle;
      if (box.TryReceive(r)) {
        for (double v : r.value) bad += v != static_cast<double>(r.id);
        box.Reply({r.id, cycle});
      }
    }
  });
  constexpr uint64_t kRequests = 20000;
  uint64_t last_cycle = 0;
  for (uint64_t id = 1; id <= kRequests; ++id) {
    const double v = static_cast<double>(id);
    while (!box.TryPost({id, {v, v, v, v}})) std::this_thread::yield();
    Reply reply{};
    while (!box.TryTakeReply(reply)) std::this_thread::yield();
    ASSERT_EQ(reply.id, id);
    ASSERT_GE(reply.cycle, last_cycle);
    last_cycle = reply.cycle;
  }
  stop = true;
  rt.join();
  EXPECT_EQ(bad.load(), 0u);
}
