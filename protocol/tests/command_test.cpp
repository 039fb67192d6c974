// Bad commands, as a table: each refused with its code and a reason that says why (issue 10).
// Nothing here has state to change; the fault tests send the same table to a running daemon and
// check that its state did not change.
#include "rotorlab/protocol/command.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace rotorlab::protocol {
namespace {

config::Deployment Rig() {
  return config::ParseDeployment(R"(
[rig]
name = "t"
controller = "pid"
output_min = [-3.0, -1.0]
output_max = [3.0, 1.0]
[controllers.pid]
plugin = "trms_pid"
[controllers.lqg]
plugin = "lqg"
)",
                                 "table.toml");
}

CommandRequest Req(std::string_view verb, std::string target = "", std::vector<double> values = {}, std::string text = "", double ramp = 0.0) {
  CommandRequest r;
  r.verb = ParseVerb(verb).value();
  r.target = std::move(target);
  r.values = std::move(values);
  r.text = std::move(text);
  r.ramp_s = ramp;
  return r;
}

TEST(CommandValidation, BadCommandsAreRefusedWithAReason) {
  const auto d = Rig();
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  struct Case {
    const char* what;
    CommandRequest req;
    CommandResult code;
    const char* reason;
  };
  const std::vector<Case> table{
      {"reference out of range", Req("reference", "", {0.2, 1.5}), CommandResult::kInvalid, "outside the rig's envelope"},
      {"reference NaN", Req("reference", "", {nan, 0.1}), CommandResult::kInvalid, "not finite"},
      {"reference inf", Req("reference", "", {0.1, -inf}), CommandResult::kInvalid, "not finite"},
      {"reference too few", Req("reference", "", {0.1}), CommandResult::kInvalid, "expected 2 reference values, got 1"},
      {"ramp negative", Req("reference", "", {0.1, 0.1}, "", -1.0), CommandResult::kInvalid, "ramp must be"},
      {"ramp NaN", Req("reference", "", {0.1, 0.1}, "", nan), CommandResult::kInvalid, "ramp must be"},
      {"unknown controller", Req("swap", "nope"), CommandResult::kInvalid, "no controller 'nope' in the deployment (configured: lqg, pid)"},
      {"path traversal", Req("swap", "../../tmp/evil"), CommandResult::kInvalid, "not a controller name"},
      {"absolute path", Req("swap", "/usr/lib/x.so"), CommandResult::kInvalid, "not a controller name"},
      {"NUL in a name", Req("swap", std::string("pid\0x", 5)), CommandResult::kInvalid, "not a controller name"},
      {"empty name", Req("shadow", ""), CommandResult::kInvalid, "not a controller name"},
      {"params traversal", Req("params", "../pid"), CommandResult::kInvalid, "not a controller name"},
      {"shadow NaN", Req("shadow", "lqg", {nan}), CommandResult::kInvalid, "shadow cycles"},
      {"shadow too long", Req("swap", "lqg", {1e12}), CommandResult::kInvalid, "shadow cycles"},
      {"shadow zero", Req("shadow", "lqg", {0}), CommandResult::kInvalid, "shadow cycles"},
      {"params not key=value", Req("params", "pid", {}, "kp"), CommandResult::kInvalid, "expected key=value"},
      {"params NaN", Req("params", "pid", {}, "kp=nan"), CommandResult::kInvalid, "not a finite number"},
      {"params bad list", Req("params", "pid", {}, "kp=1,x"), CommandResult::kInvalid, "bad number list"},
      {"too many values", Req("reference", "", std::vector<double>(17, 0.0)), CommandResult::kInvalid, "at most 16 values"},
      {"text too long", Req("params", "pid", {}, std::string(2000, 'a')), CommandResult::kInvalid, "longer than 1024"},
  };
  for (const auto& c : table) {
    const auto out = ValidateCommand(c.req, d, 2);
    ASSERT_TRUE(out.has_value()) << c.what << ": accepted";
    EXPECT_EQ(out->result, c.code) << c.what << ": " << out->message;
    EXPECT_NE(out->message.find(c.reason), std::string::npos) << c.what << ": " << out->message;
    EXPECT_EQ(out->effective_cycle, 0U) << c.what;
  }
  // And good ones pass.
  for (const auto& ok : {Req("reference", "", {0.2, 0.3}, "", 2.0), Req("swap", "lqg"), Req("shadow", "lqg", {500}), Req("params"), Req("params", "pid", {}, "kp=1.2,1"),
                         Req("reset"), Req("stop"), Req("timing_reset"), Req("params_rollback", "pid")}) {
    const auto out = ValidateCommand(ok, d, 2);
    EXPECT_FALSE(out.has_value()) << VerbName(ok.verb) << " " << ok.target << ": " << (out ? out->message : "");
  }
}

// A verb is known only by the table; anything else is refused, naming what is known.
TEST(CommandValidation, UnknownVerbsAreRefusedNamingTheKnownOnes) {
  for (const char* name : {"launch", "", "SWAP", "swap ", "stop\n"}) {
    EXPECT_FALSE(ParseVerb(name).has_value()) << name;
    const CommandOutcome out = UnknownVerb(name);
    EXPECT_EQ(out.result, CommandResult::kUnknownVerb);
    EXPECT_NE(out.message.find("unknown verb"), std::string::npos);
    EXPECT_NE(out.message.find("known: swap, shadow, reference, params, params_rollback, reset, stop, timing_reset"), std::string::npos) << out.message;
  }
  EXPECT_NE(UnknownVerb(std::string(100, 'x')).message.find(std::string(32, 'x') + "\""), std::string::npos) << "a long name is cut";
}

TEST(CommandValidation, ReplayedExpiredAndFutureCommandsAreRefused) {
  ReplayGuard guard(10.0, 4);
  const int64_t now = 1'800'000'000'000'000'000;
  const int64_t s = 1'000'000'000;
  EXPECT_FALSE(guard.Check("lab:1:rotorlab", 1, now - s, now));
  auto again = guard.Check("lab:1:rotorlab", 1, now - s, now + s);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->result, CommandResult::kRefused);
  EXPECT_NE(again->message.find("replayed"), std::string::npos);
  EXPECT_FALSE(guard.Check("lab:2:rotorlab", 1, now, now)) << "the same id from another client is another command";
  auto old = guard.Check("lab:1:rotorlab", 2, now - 11 * s, now);
  ASSERT_TRUE(old);
  EXPECT_NE(old->message.find("expired (issued 11000 ms ago)"), std::string::npos) << old->message;
  auto future = guard.Check("lab:1:rotorlab", 3, now + 11 * s, now);
  ASSERT_TRUE(future);
  EXPECT_NE(future->message.find("in the future"), std::string::npos);
  auto unstamped = guard.Check("lab:1:rotorlab", 4, 0, now);
  ASSERT_TRUE(unstamped);
  EXPECT_NE(unstamped->message.find("no issue time"), std::string::npos);
  // Capacity: 2 remembered now; 2 more fit, the fifth is a flood.
  EXPECT_FALSE(guard.Check("c", 10, now, now));
  EXPECT_FALSE(guard.Check("c", 11, now, now));
  auto flood = guard.Check("c", 12, now, now);
  ASSERT_TRUE(flood);
  EXPECT_NE(flood->message.find("too many commands"), std::string::npos);
  // Once they age out, commands are accepted again, and a replay of an aged-out one is expired.
  EXPECT_FALSE(guard.Check("c", 13, now + 11 * s, now + 11 * s));
  auto late_replay = guard.Check("lab:1:rotorlab", 1, now - s, now + 11 * s);
  ASSERT_TRUE(late_replay);
  EXPECT_NE(late_replay->message.find("expired"), std::string::npos);
  EXPECT_LE(guard.remembered(), 4U);
}

// Found by fuzz_command: a stamp near the ends of int64 overflowed the age's subtraction.
TEST(CommandValidation, StampsAtTheEndsOfInt64AreRefusedNotOverflowed) {
  ReplayGuard guard(10.0);
  const int64_t now = 1'800'000'000'000'000'000;
  for (const int64_t stamp : {std::numeric_limits<int64_t>::min(), std::numeric_limits<int64_t>::min() + 1, std::numeric_limits<int64_t>::max()}) {
    const auto out = guard.Check("c", 1, stamp, now);
    ASSERT_TRUE(out) << stamp;
    EXPECT_EQ(out->result, CommandResult::kRefused);
  }
}

}  // namespace
}  // namespace rotorlab::protocol

// `rotorlab params --set` and the swap preflight's --params: a list with commas is an array, and
// brackets write one of any length, one included.
TEST(ParseSets, ArraysWithCommasOrInBrackets) {
  const auto p = rotorlab::protocol::ParseSets("a=1,2;b=[0.5];c=[1,2,3];d=0.5;e=[]x");
  ASSERT_EQ(p.size(), 5U);
  EXPECT_EQ(std::get<std::vector<double>>(p[0].value), (std::vector<double>{1.0, 2.0}));
  EXPECT_EQ(std::get<std::vector<double>>(p[1].value), (std::vector<double>{0.5}));
  EXPECT_EQ(std::get<std::vector<double>>(p[2].value), (std::vector<double>{1.0, 2.0, 3.0}));
  EXPECT_EQ(std::get<double>(p[3].value), 0.5);
  EXPECT_EQ(std::get<std::string>(p[4].value), "[]x");  // not an array: text
  EXPECT_THROW((void)rotorlab::protocol::ParseSets("f=[1,x]"), std::invalid_argument);
  EXPECT_THROW((void)rotorlab::protocol::ParseSets("f=[]"), std::invalid_argument);  // brackets with nothing inside
}
