// Issue 24 asks whether common/'s JSON writer should give way to nlohmann::json. Both write the
// State line of `rotorlab monitor --json` (the message of every Foxglove State and every MCAP
// State record): the writer as ToJson does, nlohmann by building the object and dumping it. The
// benchmark prints the time per line of each and whether nlohmann's text is the documented one
// (it is not: it prints the shortest text that reads back, 0.1, where the writer prints 17 digits,
// 0.10000000000000001, which --json outputs, data.csv and the MCAP tests compare byte for byte).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "rotorlab/common/json.hpp"

namespace {

struct Sample {
  std::string rig = "trms", controller = "lqg";
  uint64_t cycle = 41230;
  double t = 41.229999999999997;
  std::vector<double> y{0.30012345678901234, 0.19987654321098765}, r{0.3, 0.2}, u{0.51234567890123456, -0.043210987654321};
};

std::string WithWriter(const Sample& s) {
  rotorlab::json::Writer w;
  w.BeginObject().Key("rig").String(s.rig).Key("cycle").Unsigned(s.cycle).Key("t").Number(s.t).Key("y").Numbers(s.y).Key("r").Numbers(s.r)
      .Key("u").Numbers(s.u).Key("controller").String(s.controller).EndObject();
  return w.str();
}

std::string WithNlohmann(const Sample& s) {
  nlohmann::ordered_json j;
  j["rig"] = s.rig;
  j["cycle"] = s.cycle;
  j["t"] = s.t;
  j["y"] = s.y;
  j["r"] = s.r;
  j["u"] = s.u;
  j["controller"] = s.controller;
  return j.dump();
}

void BM_StateLine_Writer(benchmark::State& state) {
  const Sample s;
  for (auto _ : state) benchmark::DoNotOptimize(WithWriter(s));
}
void BM_StateLine_Nlohmann(benchmark::State& state) {
  const Sample s;
  for (auto _ : state) benchmark::DoNotOptimize(WithNlohmann(s));
}
BENCHMARK(BM_StateLine_Writer);
BENCHMARK(BM_StateLine_Nlohmann);

}  // namespace

int main(int argc, char** argv) {
  const Sample s;
  const std::string a = WithWriter(s), b = WithNlohmann(s);
  std::printf("writer:   %s\nnlohmann: %s\nthe same bytes: %s\n", a.c_str(), b.c_str(), a == b ? "yes" : "no");
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
