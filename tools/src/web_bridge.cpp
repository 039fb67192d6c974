// `rotorlab web`: the ground station. A bridge from DDS (State, Status, Event, commands) to
// WebSocket sessions, and the page's static files, from one thread (docs/monitoring.md). Two
// protocols on the same port: the page's own at /ws, and the Foxglove WebSocket protocol for a
// client that offers foxglove.websocket.v1 (Foxglove, Lichtblick, PlotJuggler): a channel per rig
// for State, Status and Event, advertised when the rig appears and unadvertised when it goes.
//
// Who may do what: every session sees everything. Commands need the operator role, obtained by
// sending the token of --operator-token-file (the page), or by connecting with ?token=TOKEN
// (Foxglove: only such a client may publish); without that file the station is read-only. Showing
// a controller's parameters is open to everyone on the page, and so is `stop`: anyone watching may
// stop the rig (issue 10 makes the same rule for DDS participants).
#include <openssl/crypto.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>

#include "commands.hpp"
#include "rotorlab/common/json.hpp"
#include "rotorlab/common/signals.hpp"
#include "rotorlab/protocol/command.hpp"
#include "rotorlab/web/foxglove.hpp"
#include "rotorlab/web/routing.hpp"
#include "rotorlab/web/server.hpp"

namespace rotorlab::tools {
namespace {

using Clock = std::chrono::steady_clock;

std::string DefaultRoot() {
  // Installed: <prefix>/share/rotorlab/web beside <prefix>/bin, wherever the package put the
  // prefix (the compiled-in install dir is the build's prefix, not necessarily the package's).
  // From a build tree: the source tree's page.
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto beside = exe.parent_path().parent_path() / "share" / "rotorlab" / "web";
    if (std::filesystem::exists(beside / "index.html")) return beside.string();
  }
  if (std::filesystem::exists(std::string(ROTORLAB_WEB_SOURCE_DIR) + "/index.html")) return ROTORLAB_WEB_SOURCE_DIR;
  return ROTORLAB_WEB_INSTALL_DIR;
}

std::string ReadToken(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("--operator-token-file " + path + ": cannot read it");
  std::stringstream s;
  s << in.rdbuf();
  std::string token = s.str();
  while (!token.empty() && (token.back() == '\n' || token.back() == '\r' || token.back() == ' ')) token.pop_back();
  if (token.size() < 12) throw std::runtime_error("--operator-token-file " + path + ": the token must have at least 12 characters");
  return token;
}

bool TokenMatches(const std::string& given, const std::string& expected) {
  // Constant time in the token's content, so that timing does not reveal a prefix.
  return given.size() == expected.size() && CRYPTO_memcmp(given.data(), expected.data(), given.size()) == 0;
}

std::string Message(std::string_view type, const std::function<void(json::Writer&)>& body) {
  json::Writer w;
  w.BeginObject().Key("type").String(type);
  body(w);
  w.EndObject();
  return w.str();
}

namespace fox = web::foxglove;

// The page's "status" message around a Status's JSON.
std::string StatusMessage(const std::string& status_json) {
  return Message("status", [&](json::Writer& w) { w.Key("status").Raw(status_json); });
}

struct Session {
  std::string peer;
  bool op = false;
  bool foxglove = false;
  std::map<uint32_t, uint32_t> subscriptions;  // Foxglove: subscription id -> channel id
  std::map<uint32_t, std::string> publishing;  // Foxglove: the client's channel id -> rig
};

struct Pending {
  int session;
  uint64_t browser_id;  // the page's id of the command (0 for Foxglove)
  std::string what;     // Foxglove: "swap on trms", for its status message
  Clock::time_point sent;
};

// The Foxglove channels of one rig: State, Status, Event.
struct RigChannels {
  uint32_t state = 0, status = 0, event = 0;
  bool advertised = false;
};

// A message's time on the Foxglove timeline: the rig's time since its executive started.
uint64_t RigTimeNs(double t_s) { return t_s > 0 && std::isfinite(t_s) ? static_cast<uint64_t>(std::llround(t_s * 1e9)) : 0; }

// Where a Foxglove client publishes commands: /<rig>/command.
std::string CommandTopicRig(const std::string& topic) {
  const std::string suffix = "/command";
  if (topic.size() <= suffix.size() + 1 || topic[0] != '/' || topic.compare(topic.size() - suffix.size(), suffix.size(), suffix) != 0) return "";
  const std::string rig = topic.substr(1, topic.size() - suffix.size() - 1);
  return rig.find('/') == std::string::npos ? rig : "";
}

}  // namespace

int RunWeb(const ConnectOptions& connect, const WebOptions& options) {
  InstallTerminationHandler();
  const std::string token = options.operator_token_file.empty() ? "" : ReadToken(options.operator_token_file);
  const std::string root = options.root.empty() ? DefaultRoot() : options.root;
  if (!std::filesystem::exists(root + "/index.html")) {
    std::fprintf(stderr, "rotorlab web: no index.html in %s (give --root)\n", root.c_str());
    return 1;
  }
  Connection c = Connect(connect);
  ipc::DdsReader state(*c.participant, &rotorlab_msg_State_desc, ipc::kStateTopic, ipc::TopicQos::kState, 1024);
  ipc::DdsReader events(*c.participant, &rotorlab_msg_Event_desc, ipc::kEventTopic, ipc::TopicQos::kEvent);
  RigWatch watch(c);
  CommandChannel commands(c, "web");

  std::map<int, Session> sessions;
  std::map<uint64_t, Pending> pending;  // by DDS command id
  std::map<std::string, std::string> last_status;  // per rig, its last Status as JSON
  std::map<std::string, std::string> lost;         // per rig, the "lost" message while lost
  std::deque<std::string> history;                 // the last events, for sessions that join
  std::map<std::string, Clock::time_point> last_state_sent;
  std::map<std::string, RigChannels> rig_channels;  // Foxglove, per rig
  uint32_t next_channel = 1;
  const auto state_period = std::chrono::duration<double>(1.0 / options.rate_hz);
  uint64_t states_forwarded = 0;
  const std::string fox_session_id = std::to_string(getpid()) + "-" + std::to_string(std::chrono::system_clock::now().time_since_epoch().count());

  std::unique_ptr<web::WebServer> server;
  web::WebServer::Handlers handlers;
  auto send = [&](int id, const std::string& text) { server->Send(id, text); };
  auto fox_status = [&](int id, fox::Level level, const std::string& message) { server->Send(id, fox::Status(level, message)); };
  // The answer to a command: the page's reply message, or a Foxglove status message.
  auto reply = [&](int id, uint64_t browser_id, const std::string& what, int result, const std::string& message, uint64_t cycle = 0, const std::string& data = "") {
    const auto s = sessions.find(id);
    if (s != sessions.end() && s->second.foxglove) {
      std::string text = what + ": " + (result == 0 ? "applied" : "refused (" + std::to_string(result) + ")") + (message.empty() ? "" : ", " + message);
      if (result == 0 && cycle > 0) text += " at cycle " + std::to_string(cycle);
      if (!data.empty()) text += "\n" + data;
      fox_status(id, result == 0 ? fox::Level::kInfo : fox::Level::kError, text);
      return;
    }
    send(id, Message("reply", [&](json::Writer& w) {
           w.Key("id").Unsigned(browser_id).Key("result").Integer(result).Key("message").String(message).Key("effective_cycle").Unsigned(cycle);
           if (!data.empty()) w.Key("data").Raw(data);
         }));
  };
  auto channels_of = [&](const std::string& rig, const RigChannels& ch) {
    return std::vector<fox::Channel>{{ch.state, "/" + rig + "/state", "rotorlab.State", fox::StateSchema()},
                                     {ch.status, "/" + rig + "/status", "rotorlab.Status", fox::StatusSchema()},
                                     {ch.event, "/" + rig + "/event", "rotorlab.Event", fox::EventSchema()}};
  };
  auto each_foxglove = [&](const std::function<void(int, Session&)>& f) {
    for (auto& [id, s] : sessions) {
      if (s.foxglove) f(id, s);
    }
  };
  auto advertise_rig = [&](const std::string& rig) {
    RigChannels& ch = rig_channels[rig];
    if (ch.advertised) return;
    if (ch.state == 0) {
      ch.state = next_channel++;
      ch.status = next_channel++;
      ch.event = next_channel++;
    }
    ch.advertised = true;
    const std::string message = fox::Advertise(channels_of(rig, ch));
    each_foxglove([&](int id, Session&) { send(id, message); });
  };
  auto unadvertise_rig = [&](const std::string& rig) {
    const auto it = rig_channels.find(rig);
    if (it == rig_channels.end() || !it->second.advertised) return;
    it->second.advertised = false;
    const std::vector<uint32_t> ids{it->second.state, it->second.status, it->second.event};
    const std::string message = fox::Unadvertise(ids);
    each_foxglove([&](int id, Session& s) {
      for (auto sub = s.subscriptions.begin(); sub != s.subscriptions.end();) {
        sub = std::find(ids.begin(), ids.end(), sub->second) != ids.end() ? s.subscriptions.erase(sub) : std::next(sub);
      }
      send(id, message);
    });
  };
  // One message to every Foxglove subscription of a channel.
  auto forward = [&](uint32_t channel, uint64_t t_ns, const std::string& payload) {
    each_foxglove([&](int id, Session& s) {
      for (const auto& [sub, ch] : s.subscriptions) {
        if (ch == channel) server->Send(id, fox::MessageData(sub, t_ns, payload), true);
      }
    });
  };

  // A command from the page (its "command" message) or from a Foxglove client (a message on
  // /<rig>/command), checked and sent alike.
  auto submit = [&](int id, Session& s, uint64_t browser_id, const nlohmann::json& m, std::string rig) {
    auto str = [&](const char* key) { return m.contains(key) && m[key].is_string() ? m[key].get<std::string>() : std::string(); };
    const std::string verb_name = str("verb"), target = str("target"), text_arg = str("text");
    if (rig.empty()) rig = c.rig_filter;
    const std::string what = verb_name + (rig.empty() ? "" : " on " + rig);
    const auto parsed = protocol::ParseVerb(verb_name);
    if (!parsed) return reply(id, browser_id, what, static_cast<int>(protocol::CommandResult::kUnknownVerb), protocol::UnknownVerb(verb_name).message);
    const protocol::Verb verb = *parsed;
    const bool query = verb == protocol::Verb::kParams && text_arg.empty();  // shows the parameters, changes nothing
    // Every verb but those anyone may send (stop) needs the operator's sign-in.
    if (protocol::Info(verb).role != protocol::Role::kAnyone && !query && !s.op) return reply(id, browser_id, what, static_cast<int>(protocol::CommandResult::kRefused), "not authorised: sign in as operator first");
    if (rig.empty() || rig.size() > 48 || target.size() > 48 || text_arg.size() > 1024) return reply(id, browser_id, what, static_cast<int>(protocol::CommandResult::kInvalid), "rig, target or text missing or too long");
    std::vector<double> values;
    if (m.contains("values")) {
      if (!m["values"].is_array() || m["values"].size() > 16) return reply(id, browser_id, what, static_cast<int>(protocol::CommandResult::kInvalid), "values: an array of at most 16 numbers");
      for (const auto& v : m["values"]) {
        if (!v.is_number() || !std::isfinite(v.get<double>())) return reply(id, browser_id, what, static_cast<int>(protocol::CommandResult::kInvalid), "values: finite numbers only");
        values.push_back(v.get<double>());
      }
    }
    const double ramp_s = m.contains("ramp_s") && m["ramp_s"].is_number() ? m["ramp_s"].get<double>() : 0.0;
    if (!std::isfinite(ramp_s) || ramp_s < 0) return reply(id, browser_id, what, static_cast<int>(protocol::CommandResult::kInvalid), "ramp_s: a finite number >= 0");
    uint64_t dds_id = 0;
    try {
      if (!commands.Ready(verb, rig)) return reply(id, browser_id, what, static_cast<int>(protocol::CommandResult::kTimeout), "rig '" + rig + "': its command reader is not reachable");
      const std::string peer_ip = s.peer.substr(0, s.peer.find(':'));
      dds_id = commands.Send(rig, verb, target, values, ramp_s, text_arg, peer_ip);
    } catch (const std::exception& e) {  // DDS Security: the bridge's identity may not send this verb
      return reply(id, browser_id, what, static_cast<int>(protocol::CommandResult::kRefused), e.what());
    }
    if (dds_id == 0) return reply(id, browser_id, what, static_cast<int>(protocol::CommandResult::kTimeout), "DDS write failed");
    pending[dds_id] = Pending{id, browser_id, what, Clock::now()};
  };

  auto on_station_message = [&](int id, Session& s, const std::string& text) {
    nlohmann::json m;
    try {
      m = nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
      send(id, Message("error", [&](json::Writer& w) { w.Key("message").String(std::string("not JSON: ") + e.what()); }));
      return;
    }
    const std::string type = m.is_object() && m.contains("type") && m["type"].is_string() ? m["type"].get<std::string>() : "";
    if (type == "auth") {
      const bool ok = !token.empty() && m.contains("token") && m["token"].is_string() && TokenMatches(m["token"].get<std::string>(), token);
      s.op = ok;
      std::fprintf(stderr, "rotorlab web: session %d from %s: operator sign-in %s\n", id, s.peer.c_str(), ok ? "accepted" : "refused");
      send(id, Message("auth", [&](json::Writer& w) {
             w.Key("operator").Bool(ok).Key("message").String(ok ? "signed in as operator"
                                                                  : token.empty() ? "this station is read-only (started without --operator-token-file)"
                                                                                  : "wrong operator token");
           }));
      return;
    }
    if (type != "command") {
      send(id, Message("error", [&](json::Writer& w) { w.Key("message").String("unknown message type \"" + type + "\" (known: auth, command)"); }));
      return;
    }
    const uint64_t browser_id = m.contains("id") && m["id"].is_number_unsigned() ? m["id"].get<uint64_t>() : 0;
    submit(id, s, browser_id, m, m.contains("rig") && m["rig"].is_string() ? m["rig"].get<std::string>() : "");
  };

  auto on_foxglove_message = [&](int id, Session& s, const std::string& data, bool binary) {
    fox::ClientMessage m;
    try {
      m = binary ? fox::ParseBinary(data) : fox::ParseText(data);
    } catch (const std::invalid_argument& e) {
      return fox_status(id, fox::Level::kError, std::string("malformed message: ") + e.what());
    }
    using Op = fox::ClientMessage::Op;
    switch (m.op) {
      case Op::kSubscribe:
        for (const auto& [sub, channel] : m.subscriptions) {
          const auto rig = std::find_if(rig_channels.begin(), rig_channels.end(), [&](const auto& r) {
            return r.second.advertised && (channel == r.second.state || channel == r.second.status || channel == r.second.event);
          });
          if (rig == rig_channels.end()) {
            fox_status(id, fox::Level::kWarning, "channel " + std::to_string(channel) + " is not advertised");
            continue;
          }
          s.subscriptions[sub] = channel;
          // The rig's last Status at once, as DDS keeps it for a late reader (transient-local).
          const auto st = last_status.find(rig->first);
          if (channel == rig->second.status && st != last_status.end()) server->Send(id, fox::MessageData(sub, 0, st->second), true);
        }
        return;
      case Op::kUnsubscribe:
        for (const uint32_t sub : m.ids) s.subscriptions.erase(sub);
        return;
      case Op::kAdvertise:
        for (const fox::ClientChannel& ch : m.channels) {
          if (!s.op) {
            fox_status(id, fox::Level::kError, "publishing on " + ch.topic + " refused: not authorised (connect with ?token=<the operator token>)");
            continue;
          }
          const std::string rig = CommandTopicRig(ch.topic);
          if (rig.empty() || ch.encoding != "json") {
            fox_status(id, fox::Level::kError, "publishing on " + ch.topic + " (" + ch.encoding + ") refused: commands go to /<rig>/command as json");
            continue;
          }
          s.publishing[ch.id] = rig;
        }
        return;
      case Op::kUnadvertise:
        for (const uint32_t ch : m.ids) s.publishing.erase(ch);
        return;
      case Op::kMessageData: {
        const auto ch = s.publishing.find(m.channel_id);
        if (!s.op || ch == s.publishing.end()) {
          return fox_status(id, fox::Level::kError, "message on channel " + std::to_string(m.channel_id) + " refused: " + (s.op ? "not an advertised command channel" : "not authorised"));
        }
        nlohmann::json command;
        try {
          command = nlohmann::json::parse(m.payload);
        } catch (const nlohmann::json::exception& e) {
          return fox_status(id, fox::Level::kError, std::string("command not JSON: ") + e.what());
        }
        if (!command.is_object()) return fox_status(id, fox::Level::kError, "a command is a JSON object {\"verb\", \"target\", \"values\", \"ramp_s\", \"text\"}");
        submit(id, s, 0, command, ch->second);
        return;
      }
      case Op::kUnsupported: return fox_status(id, fox::Level::kWarning, "\"" + m.name + "\" is not supported by rotorlab web");
    }
  };

  handlers.on_open = [&](int id, const web::WebServer::SessionInfo& info) {
    Session& s = sessions[id];
    s.peer = info.peer;
    s.foxglove = info.subprotocol == fox::kSubprotocol;
    if (s.foxglove) {
      const std::string given = web::QueryValue(info.query, "token");
      s.op = !token.empty() && !given.empty() && TokenMatches(given, token);
      std::fprintf(stderr, "rotorlab web: Foxglove session %d from %s%s\n", id, s.peer.c_str(), s.op ? " (operator)" : "");
      send(id, fox::ServerInfo("rotorlab web", !token.empty(), {{"dds_domain", std::to_string(c.domain)}, {"rig_filter", c.rig_filter}}, fox_session_id));
      if (!given.empty() && !s.op) fox_status(id, fox::Level::kWarning, token.empty() ? "this station is read-only (started without --operator-token-file)" : "wrong operator token: read-only");
      for (const auto& [rig, ch] : rig_channels) {
        if (ch.advertised) send(id, fox::Advertise(channels_of(rig, ch)));
      }
      return;
    }
    std::fprintf(stderr, "rotorlab web: session %d from %s\n", id, s.peer.c_str());
    send(id, Message("hello", [&](json::Writer& w) {
           w.Key("operator").Bool(false).Key("operator_possible").Bool(!token.empty()).Key("rate_hz").Number(options.rate_hz);
           w.Key("domain").Integer(c.domain).Key("rig_filter").String(c.rig_filter);
         }));
    for (const auto& [rig, status_json] : last_status) send(id, StatusMessage(status_json));
    for (const auto& m : history) send(id, m);
    for (const auto& [rig, m] : lost) send(id, m);
  };
  handlers.on_close = [&](int id, const std::string& why) {
    const auto it = sessions.find(id);
    if (it == sessions.end()) return;
    std::fprintf(stderr, "rotorlab web: session %d from %s closed%s%s\n", id, it->second.peer.c_str(), why.empty() ? "" : ": ", why.c_str());
    sessions.erase(it);
  };
  handlers.on_message = [&](int id, const std::string& data, bool binary) {
    const auto it = sessions.find(id);
    if (it == sessions.end()) return;
    if (it->second.foxglove) return on_foxglove_message(id, it->second, data, binary);
    if (binary) return server->Close(id, "binary messages are not part of the protocol");
    on_station_message(id, it->second, data);
  };

  web::WebServer::Options server_options;
  server_options.bind = options.bind;
  server_options.port = options.port;
  server_options.root = root;
  server_options.subprotocols = {fox::kSubprotocol};
  server = std::make_unique<web::WebServer>(server_options, handlers);
  std::fprintf(stderr, "rotorlab web: ground station at http://%s:%d/, Foxglove WebSocket at ws://%s:%d/ (DDS domain %d%s%s), %s\n", options.bind.c_str(),
               server->port(), options.bind.c_str(), server->port(), c.domain, c.rig_filter.empty() ? "" : ", rig ", c.rig_filter.c_str(),
               token.empty() ? "read-only (no --operator-token-file)" : "operator commands with the token");
  if (!options.port_file.empty()) std::ofstream(options.port_file) << server->port() << "\n";

  while (!TerminationRequested()) {
    server->Poll(10);
    const auto now = Clock::now();
    state.TakeEach<rotorlab_msg_State>([&](const rotorlab_msg_State& m) {
      if (!c.rig_filter.empty() && c.rig_filter != m.rig) return;
      // Clients get State at --rate, not at the daemon's: the newest sample each period.
      auto& last = last_state_sent[m.rig];
      if (now - last < state_period) return;
      last = now;
      ++states_forwarded;
      const std::string state_json = ToJson(Decode(m));
      server->Broadcast(Message("state", [&](json::Writer& w) { w.Key("state").Raw(state_json); }));
      const auto ch = rig_channels.find(m.rig);
      if (ch != rig_channels.end() && ch->second.advertised) forward(ch->second.state, RigTimeNs(m.t), state_json);
    });
    for (const auto& change : watch.Poll([&](const rotorlab_msg_Status& st) {
           const std::string status_json = StatusJson(st);
           last_status[st.rig] = status_json;
           server->Broadcast(StatusMessage(status_json));
           if (std::string(st.mode) != "stopped") advertise_rig(st.rig);
           const auto ch = rig_channels.find(st.rig);
           if (ch != rig_channels.end() && ch->second.advertised) forward(ch->second.status, RigTimeNs(st.uptime_s), status_json);
         })) {
      if (change.kind == RigWatch::Change::kLost) {
        lost[change.rig] = Message("lost", [&](json::Writer& w) { w.Key("rig").String(change.rig).Key("why").String(change.why).Key("silent_s").Number(change.silent_s); });
        server->Broadcast(lost[change.rig]);
        unadvertise_rig(change.rig);
      } else {
        lost.erase(change.rig);
        server->Broadcast(Message("back", [&](json::Writer& w) { w.Key("rig").String(change.rig); }));
        advertise_rig(change.rig);
      }
    }
    events.TakeEach<rotorlab_msg_Event>([&](const rotorlab_msg_Event& e) {
      if (!c.rig_filter.empty() && c.rig_filter != e.rig) return;
      const std::string event_json = EventJson(e);
      history.push_back(Message("event", [&](json::Writer& w) { w.Key("event").Raw(event_json); }));
      if (history.size() > static_cast<size_t>(ipc::kEventHistory)) history.pop_front();
      server->Broadcast(history.back());
      const auto ch = rig_channels.find(e.rig);
      if (ch != rig_channels.end() && ch->second.advertised) forward(ch->second.event, RigTimeNs(e.t), event_json);
    });
    commands.TakeReplies([&](const rotorlab_msg_CommandReply& r) {
      const auto it = pending.find(r.id);
      if (it == pending.end()) return;
      reply(it->second.session, it->second.browser_id, it->second.what, r.result, r.message, r.effective_cycle, r.text);
      pending.erase(it);
    });
    for (auto it = pending.begin(); it != pending.end();) {
      if (now - it->second.sent > std::chrono::duration<double>(connect.timeout_s)) {
        reply(it->second.session, it->second.browser_id, it->second.what, static_cast<int>(protocol::CommandResult::kTimeout), "no reply from the rig within the timeout");
        it = pending.erase(it);
      } else {
        ++it;
      }
    }
  }
  std::fprintf(stderr, "rotorlab web: stopped; %llu State samples forwarded, %llu slow sessions dropped, %llu connections refused over a limit\n",
               static_cast<unsigned long long>(states_forwarded), static_cast<unsigned long long>(server->dropped_slow_sessions()),
               static_cast<unsigned long long>(server->refused_connections()));
  return 0;
}

}  // namespace rotorlab::tools
