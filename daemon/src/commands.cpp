// The command thread (non-RT): takes Command samples addressed to this rig from DDS, validates
// them, hands what needs the RT thread to it through the mailbox (applied at a cycle boundary)
// and answers each with a CommandReply carrying the cycle at which it took effect.
// Verbs today: timing_reset. Hot swap, references, parameters and stop come with issue 5.
#include <spdlog/spdlog.h>

#include <chrono>
#include <string>
#include <thread>

#include "rotorlab/daemon/command_codes.hpp"
#include "rotorlab/daemon/executive.hpp"

namespace rotorlab::daemon {

void Executive::CommandThreadMain() {
  // Wait at most this long for the RT thread to reach a cycle boundary (lockstep may be idle).
  constexpr auto kApplyTimeout = std::chrono::seconds(1);
  auto reply = [this](const rotorlab_msg_Command& cmd, CommandResult result, const std::string& message, uint64_t cycle) {
    rotorlab_msg_CommandReply r{};
    ipc::CopyString(r.rig, config_.rig.name);
    ipc::CopyString(r.client, cmd.client);
    r.id = cmd.id;
    r.result = static_cast<int32_t>(result);
    ipc::CopyString(r.message, message);
    r.effective_cycle = cycle;
    (void)reply_writer_->Write(&r);
    if (result == CommandResult::kOk) spdlog::info("command {} from {}: {} at cycle {}", cmd.verb, cmd.client, message, cycle);
    else spdlog::warn("command {} from {} refused: {}", cmd.verb, cmd.client, message);
  };
  auto apply = [&](const rotorlab_msg_Command& cmd, RtRequestMessage request, const char* what) {
    const auto deadline = std::chrono::steady_clock::now() + kApplyTimeout;
    while (!mailbox_.TryPost(request)) {
      if (std::chrono::steady_clock::now() > deadline) return reply(cmd, CommandResult::kTimeout, "busy: an earlier request is still pending", 0);
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    RtReplyMessage answer{};
    while (!mailbox_.TryTakeReply(answer)) {
      if (std::chrono::steady_clock::now() > deadline) {
        // Still pending: it will take effect at the next cycle; say so rather than guess the cycle.
        return reply(cmd, CommandResult::kTimeout, "queued, not yet applied: the RT loop did not reach a cycle boundary within 1 s", 0);
      }
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    reply(cmd, CommandResult::kOk, what, answer.effective_cycle);
  };

  while (!stop_.load()) {
    if (!command_reader_->WaitForData(0.1)) continue;
    command_reader_->TakeEach<rotorlab_msg_Command>([&](const rotorlab_msg_Command& cmd) {
      if (config_.rig.name != cmd.rig) return;  // another rig's command on the same domain
      const std::string verb = cmd.verb;
      if (verb == "timing_reset") {
        apply(cmd, {RtRequestMessage::kTimingReset}, "timing histograms reset");
      } else {
        reply(cmd, CommandResult::kUnknownVerb, "unknown verb \"" + verb + "\" (known: timing_reset)", 0);
      }
    });
  }
}

}  // namespace rotorlab::daemon
