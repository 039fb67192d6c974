#include "dds_client.hpp"

#include <cstdio>

#include "rotorlab/common/json.hpp"
#include "rotorlab/config/deployment.hpp"

namespace rotorlab::tools {

Connection Connect(const ConnectOptions& options) {
  Connection c;
  int domain = 0;
  bool loopback = options.loopback;
  if (!options.config_path.empty()) {
    const auto d = config::LoadDeployment(options.config_path);
    domain = d.dds.domain;
    loopback = loopback || d.dds.loopback;
    c.rig_filter = d.rig.name;
  }
  if (options.domain >= 0) domain = options.domain;
  if (!options.rig.empty()) c.rig_filter = options.rig;
  c.domain = domain;
  c.participant = std::make_unique<ipc::DdsParticipant>(domain, loopback);
  return c;
}

StateSample Decode(const rotorlab_msg_State& s) {
  StateSample out;
  out.rig = s.rig;
  out.cycle = s.cycle;
  out.t = s.t;
  out.y.assign(s.y._buffer, s.y._buffer + s.y._length);
  out.r.assign(s.r._buffer, s.r._buffer + s.r._length);
  out.u.assign(s.u._buffer, s.u._buffer + s.u._length);
  out.controller = s.controller;
  return out;
}

std::string ToJson(const StateSample& s) {
  json::Writer w;
  w.BeginObject()
      .Key("rig").String(s.rig)
      .Key("cycle").Unsigned(s.cycle)
      .Key("t").Number(s.t)
      .Key("y").Numbers(s.y)
      .Key("r").Numbers(s.r)
      .Key("u").Numbers(s.u)
      .Key("controller").String(s.controller)
      .EndObject();
  return w.str();
}

std::string NoAnswerMessage(const char* what, const Connection& c, double timeout_s) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "no %s from %s%s%s on DDS domain %d within %.1f s - is rotorlabd running (and on this domain)?", what,
                c.rig_filter.empty() ? "any rig" : "rig '", c.rig_filter.c_str(), c.rig_filter.empty() ? "" : "'", c.domain, timeout_s);
  return buf;
}

}  // namespace rotorlab::tools
