// One model step per plant: an RK4 step of the simulator's length (4 evaluations of f), with the
// held input and no disturbance, as rotorlab-sim integrates. The counter x_realtime is simulated
// seconds per wall-clock second (how many times faster than real time the plant alone runs).
#include <benchmark/benchmark.h>

#include <array>

#include "rotorlab/control/integrators.hpp"
#include "rotorlab/plants/plant_factory.hpp"

namespace {

void StepPlant(benchmark::State& state, const char* name, rotorlab::PlantSettings settings, double h_s) {
  const auto plant = rotorlab::plants::MakePlant(name, settings);
  std::array<double, 16> x{}, u{};
  const std::span<double> xs(x.data(), plant->num_states());
  const std::span<double> us(u.data(), plant->num_inputs());
  // A moving operating point: the trim (hover) with a small extra input.
  (void)plant->Trim(0.2, xs, us);
  for (double& v : us) v *= 1.05;
  auto f = [&plant](std::span<const double> xv, std::span<const double> uv, std::span<double> xdot) noexcept { plant->Derivative(xv, uv, xdot); };
  for (auto _ : state) {
    rotorlab::control::Rk4Step(f, xs, std::span<const double>(us), h_s);
    benchmark::DoNotOptimize(x);
  }
  state.counters["x_realtime"] = benchmark::Counter(h_s * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void TrmsTB(benchmark::State& s) { StepPlant(s, "trms", {}, 1e-3); }
void TrmsTA(benchmark::State& s) { StepPlant(s, "trms", {"trms", {{"model", std::string("TA"), 0}}, {}, {}}, 1e-3); }
void Ce150(benchmark::State& s) { StepPlant(s, "ce150", {}, 2e-3); }
void Quadrotor(benchmark::State& s) { StepPlant(s, "quadrotor", {}, 1e-3); }

}  // namespace

BENCHMARK(TrmsTB);
BENCHMARK(TrmsTA);
BENCHMARK(Ce150);
BENCHMARK(Quadrotor);
BENCHMARK_MAIN();
