// Commands to a rig (docs/architecture.md §4): over DDS, publish one Command on the verb's topic and wait for
// the CommandReply with the same client and id; or, with --socket, one JSON line to the daemon's
// local command socket (docs/security.md). swap, shadow, set reference, params, reset, stop,
// timing reset.
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "commands.hpp"
#include "rotorlab/common/json.hpp"

namespace rotorlab::tools {
namespace {

// For printf: the verb table's names are string literals, so their data() ends in a NUL.
const char* VerbText(protocol::Verb v) { return protocol::VerbName(v).data(); }

struct Reply {
  std::string rig;
  uint64_t id = 0;
  int result = 0;
  std::string message;
  uint64_t effective_cycle = 0;
  std::string data;  // JSON payload, "" if none
};

// How much longer than --timeout a reply may take: a swap or shadow runs the candidate's
// preflight first ([swap] preflight, seconds of simulated closed loop, docs/sdk.md).
double ReplyAllowanceS(protocol::Verb verb) noexcept { return verb == protocol::Verb::kSwap || verb == protocol::Verb::kShadow ? 60.0 : 0.0; }

// A swap's reply for a person: the preflight's verdict in one line, not its whole report.
void PrintData(const std::string& data) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(data);
  } catch (const std::exception&) {
    std::printf("%s\n", data.c_str());
    return;
  }
  if (j.is_object() && j.contains("preflight")) {
    const auto& p = j["preflight"];
    std::printf("preflight: %s in %.0f ms, from %s\n", p.value("passed", false) ? "passed" : "failed", p.value("ms", 0.0),
                p.value("from", std::string()) == "rig" ? "the rig's current state" : "the deployment's initial state");
    j.erase("preflight");
    if (j.empty()) return;
  }
  std::printf("%s\n", j.dump().c_str());
}

// Over DDS. Exit code in *rc when there is no reply.
std::optional<Reply> ViaDds(const ConnectOptions& connect, const CommandOptions& command, int* rc) {
  Connection c = Connect(connect);
  if (c.rig_filter.empty()) {
    std::fprintf(stderr, "rotorlab: which rig? give --rig NAME or -c DEPLOYMENT\n");
    *rc = 1;
    return std::nullopt;
  }
  CommandChannel channel(c, "rotorlab");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(connect.timeout_s);
  bool ready = false;
  try {
    while (!(ready = channel.Ready(command.verb, c.rig_filter)) && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  } catch (const std::exception& e) {  // DDS Security: this identity may not send the verb
    std::fprintf(stderr, "rotorlab %s: refused here: %s\n", VerbText(command.verb), e.what());
    *rc = 4;
    return std::nullopt;
  }
  if (!ready) {
    std::fprintf(stderr, "rotorlab %s: %s\n", VerbText(command.verb), NoAnswerMessage("command reader", c, connect.timeout_s).c_str());
    *rc = 2;
    return std::nullopt;
  }
  const uint64_t id = channel.Send(c.rig_filter, command.verb, command.target, command.values, command.ramp_s, command.text);
  if (id == 0) {
    std::fprintf(stderr, "rotorlab %s: DDS write failed\n", VerbText(command.verb));
    *rc = 1;
    return std::nullopt;
  }
  std::optional<Reply> reply;
  const auto reply_deadline = deadline + std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(ReplyAllowanceS(command.verb)));
  while (!reply && std::chrono::steady_clock::now() < reply_deadline) {
    channel.WaitForReply(0.1);
    channel.TakeReplies([&](const rotorlab_msg_CommandReply& r) {
      if (r.id == id) reply = Reply{r.rig, r.id, r.result, r.message, r.effective_cycle, r.text};
    });
  }
  if (!reply) {
    std::fprintf(stderr, "rotorlab %s: %s\n", VerbText(command.verb), NoAnswerMessage("reply", c, connect.timeout_s).c_str());
    *rc = 2;
  }
  return reply;
}

// Over the daemon's local socket: one request line, one reply line.
std::optional<Reply> ViaSocket(const ConnectOptions& connect, const CommandOptions& command, int* rc) {
  auto fail = [&](const std::string& why) {
    std::fprintf(stderr, "rotorlab %s: local socket %s: %s\n", VerbText(command.verb), connect.socket.c_str(), why.c_str());
    *rc = 2;
    return std::nullopt;
  };
  sockaddr_un addr{};
  if (connect.socket.size() >= sizeof addr.sun_path) return fail("path too long");
  const int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  addr.sun_family = AF_UNIX;
  connect.socket.copy(addr.sun_path, connect.socket.size());
  if (fd < 0 || ::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    const std::string why = std::strerror(errno);
    if (fd >= 0) close(fd);
    return fail(why + " (is rotorlabd running with commands.local_socket, and may you open it?)");
  }
  json::Writer w;
  w.BeginObject().Key("verb").String(std::string(protocol::VerbName(command.verb))).Key("target").String(command.target).Key("values").Numbers(command.values);
  w.Key("ramp_s").Number(command.ramp_s).Key("text").String(command.text).EndObject();
  const std::string line = w.str() + "\n";
  (void)!write(fd, line.data(), line.size());
  std::string in;
  char buf[4096];
  pollfd p{fd, POLLIN, 0};
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(connect.timeout_s + ReplyAllowanceS(command.verb));
  while (in.find('\n') == std::string::npos && std::chrono::steady_clock::now() < deadline && poll(&p, 1, 100) >= 0) {
    if ((p.revents & (POLLIN | POLLHUP)) == 0) continue;
    const ssize_t n = read(fd, buf, sizeof buf);
    if (n <= 0) break;
    in.append(buf, static_cast<size_t>(n));
  }
  close(fd);
  try {
    const auto j = nlohmann::json::parse(in.substr(0, in.find('\n')));
    Reply r;
    r.rig = connect.rig.empty() ? "local" : connect.rig;
    r.result = j.at("result").get<int>();
    r.message = j.at("message").get<std::string>();
    r.effective_cycle = j.at("effective_cycle").get<uint64_t>();
    if (j.contains("data")) r.data = j["data"].dump();
    return r;
  } catch (const std::exception&) {
    return fail(in.empty() ? "no reply" : "unreadable reply");
  }
}

}  // namespace

int RunCommand(const ConnectOptions& connect, const CommandOptions& command) {
  int rc = 0;
  const std::optional<Reply> reply = connect.socket.empty() ? ViaDds(connect, command, &rc) : ViaSocket(connect, command, &rc);
  if (!reply) return rc;
  if (command.json) {
    json::Writer w;
    w.BeginObject().Key("rig").String(reply->rig).Key("verb").String(std::string(protocol::VerbName(command.verb))).Key("id").Unsigned(reply->id);
    w.Key("result").Integer(reply->result).Key("message").String(reply->message).Key("effective_cycle").Unsigned(reply->effective_cycle);
    if (!reply->data.empty()) w.Key("data").Raw(reply->data);
    w.EndObject();
    std::printf("%s\n", w.str().c_str());
  } else if (reply->result == 0) {
    if (reply->effective_cycle > 0) std::printf("%s: %s (cycle %llu)\n", reply->rig.c_str(), reply->message.c_str(), static_cast<unsigned long long>(reply->effective_cycle));
    else std::printf("%s: %s\n", reply->rig.c_str(), reply->message.c_str());
    if (!reply->data.empty()) PrintData(reply->data);
  } else {
    std::fprintf(stderr, "rotorlab %s: refused by %s (code %d): %s\n", VerbText(command.verb), reply->rig.c_str(), reply->result, reply->message.c_str());
  }
  return reply->result == 0 ? 0 : 4;
}

}  // namespace rotorlab::tools
