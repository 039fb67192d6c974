// Commands to a rig over DDS (design.md §4): publish one Command, wait for the CommandReply with
// the same client and id. `rotorlab timing reset` today; the hot-swap issue adds swap, set, stop.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <random>
#include <thread>

#include "commands.hpp"
#include "rotorlab/common/json.hpp"

namespace rotorlab::tools {
namespace {

std::string ClientName() {
  char host[64] = "host";
  gethostname(host, sizeof host - 1);
  return std::string(host) + ":" + std::to_string(getpid()) + ":rotorlab";
}

}  // namespace

int RunCommand(const ConnectOptions& connect, const CommandOptions& command) {
  Connection c = Connect(connect);
  if (c.rig_filter.empty()) {
    std::fprintf(stderr, "rotorlab: which rig? give --rig NAME or -c DEPLOYMENT\n");
    return 1;
  }
  ipc::DdsWriter writer(*c.participant, &rotorlab_msg_Command_desc, ipc::kCommandTopic, ipc::TopicQos::kCommand);
  ipc::DdsReader replies(*c.participant, &rotorlab_msg_CommandReply_desc, ipc::kCommandReplyTopic, ipc::TopicQos::kCommand);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(connect.timeout_s);
  // A reliable writer delivers only to readers it has discovered: wait for the daemon's.
  while (writer.MatchedReaders() == 0 && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  if (writer.MatchedReaders() == 0) {
    std::fprintf(stderr, "rotorlab %s: %s\n", command.verb.c_str(), NoAnswerMessage("command reader", c, connect.timeout_s).c_str());
    return 2;
  }
  rotorlab_msg_Command cmd{};
  ipc::CopyString(cmd.rig, c.rig_filter);
  const std::string client = ClientName();
  ipc::CopyString(cmd.client, client);
  cmd.id = std::random_device{}() | (static_cast<uint64_t>(std::random_device{}()) << 32);
  ipc::CopyString(cmd.verb, command.verb);
  ipc::CopyString(cmd.target, command.target);
  std::vector<double> values = command.values;
  ipc::BindSequence(cmd.values, values.data(), static_cast<uint32_t>(values.size()));
  cmd.ramp_s = command.ramp_s;
  ipc::CopyString(cmd.text, command.text);
  if (!writer.Write(&cmd)) {
    std::fprintf(stderr, "rotorlab %s: DDS write failed\n", command.verb.c_str());
    return 1;
  }
  bool answered = false;
  rotorlab_msg_CommandReply reply{};
  while (!answered && std::chrono::steady_clock::now() < deadline) {
    replies.WaitForData(0.1);
    replies.TakeEach<rotorlab_msg_CommandReply>([&](const rotorlab_msg_CommandReply& r) {
      if (r.id == cmd.id && client == r.client) {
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
