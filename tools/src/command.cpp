// Commands to a rig over DDS (design.md §4): publish one Command, wait for the CommandReply with
// the same client and id (swap, shadow, set reference, params, reset, stop, timing reset).
#include <chrono>
#include <cstdio>
#include <thread>

#include "commands.hpp"
#include "rotorlab/common/json.hpp"

namespace rotorlab::tools {

int RunCommand(const ConnectOptions& connect, const CommandOptions& command) {
  Connection c = Connect(connect);
  if (c.rig_filter.empty()) {
    std::fprintf(stderr, "rotorlab: which rig? give --rig NAME or -c DEPLOYMENT\n");
    return 1;
  }
  CommandChannel channel(c, "rotorlab");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(connect.timeout_s);
  // A reliable writer delivers only to readers it has discovered: wait for the daemon's.
  uint32_t matched = 0;
  try {
    while ((matched = channel.matched(command.verb)) == 0 && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  } catch (const std::exception& e) {  // DDS Security: this identity may not send the verb
    std::fprintf(stderr, "rotorlab %s: refused here: %s\n", command.verb.c_str(), e.what());
    return 4;
  }
  if (matched == 0) {
    std::fprintf(stderr, "rotorlab %s: %s\n", command.verb.c_str(), NoAnswerMessage("command reader", c, connect.timeout_s).c_str());
    return 2;
  }
  const uint64_t id = channel.Send(c.rig_filter, command.verb, command.target, command.values, command.ramp_s, command.text);
  if (id == 0) {
    std::fprintf(stderr, "rotorlab %s: DDS write failed\n", command.verb.c_str());
    return 1;
  }
  bool answered = false;
  rotorlab_msg_CommandReply reply{};
  while (!answered && std::chrono::steady_clock::now() < deadline) {
    channel.WaitForReply(0.1);
    channel.TakeReplies([&](const rotorlab_msg_CommandReply& r) {
      if (r.id == id) {
        reply = r;
        answered = true;
      }
    });
  }
  if (!answered) {
    std::fprintf(stderr, "rotorlab %s: %s\n", command.verb.c_str(), NoAnswerMessage("reply", c, connect.timeout_s).c_str());
    return 2;
  }
  if (command.json) {
    json::Writer w;
    w.BeginObject().Key("rig").String(reply.rig).Key("verb").String(command.verb).Key("id").Unsigned(reply.id);
    w.Key("result").Integer(reply.result).Key("message").String(reply.message).Key("effective_cycle").Unsigned(reply.effective_cycle);
    if (reply.text[0] != '\0') w.Key("data").Raw(reply.text);
    w.EndObject();
    std::printf("%s\n", w.str().c_str());
  } else if (reply.result == 0) {
    if (reply.effective_cycle > 0) std::printf("%s: %s (cycle %llu)\n", reply.rig, reply.message, static_cast<unsigned long long>(reply.effective_cycle));
    else std::printf("%s: %s\n", reply.rig, reply.message);
    if (reply.text[0] != '\0') std::printf("%s\n", reply.text);
  } else {
    std::fprintf(stderr, "rotorlab %s: refused by %s (code %d): %s\n", command.verb.c_str(), reply.rig, reply.result, reply.message);
  }
  return reply.result == 0 ? 0 : 4;
}

}  // namespace rotorlab::tools
