#pragma once
// rotorlab-sim --log FILE: one CSV row per sample period with the simulated time, the sample's
// sequence number, whether it was lost, the published outputs, the applied inputs, the
// disturbances and the plant state, numbers as ExactText (17 significant digits: a double
// round-trips, so two lockstep runs compare byte for byte). Columns: docs/simulator.md. Not
// realtime-safe (stdio): rotorlab-sim writes it from a thread of its own (sim_log_queue.hpp).

#include <cstdio>
#include <span>
#include <stdexcept>
#include <string>

#include "rotorlab/common/number_text.hpp"
#include "simulator.hpp"

namespace rotorlab::sim {

class SimLog {
 public:
  /// An empty path disables the log (Row does nothing). @throws std::runtime_error if the file
  /// cannot be created.
  SimLog(const std::string& path, const plants::Plant& plant) {
    if (path.empty()) return;
    file_ = std::fopen(path.c_str(), "w");
    if (file_ == nullptr) throw std::runtime_error("cannot create the log file " + path);
    std::setvbuf(file_, nullptr, _IOFBF, 1 << 20);
    std::fputs("t_s,seq,lost", file_);
    for (auto n : plant.output_names()) std::fprintf(file_, ",y_%.*s", static_cast<int>(n.size()), n.data());
    for (auto n : plant.input_names()) std::fprintf(file_, ",u_%.*s", static_cast<int>(n.size()), n.data());
    for (auto n : plant.disturbance_names()) std::fprintf(file_, ",d_%.*s", static_cast<int>(n.size()), n.data());
    for (auto n : plant.state_names()) std::fprintf(file_, ",x_%.*s", static_cast<int>(n.size()), n.data());
    std::fputc('\n', file_);
  }
  SimLog(const SimLog&) = delete;
  SimLog& operator=(const SimLog&) = delete;
  ~SimLog() {
    if (file_ != nullptr) std::fclose(file_);
  }

  void Row(const Simulator& sim, uint64_t seq, bool lost, std::span<const double> y) {
    Row(sim.time_s(), seq, lost, y, sim.applied_input(), sim.disturbance(), sim.state());
  }
  /// A row from values kept earlier (the in-process engine writes its log after the run).
  void Row(double t_s, uint64_t seq, bool lost, std::span<const double> y, std::span<const double> u, std::span<const double> d,
           std::span<const double> x) {
    if (file_ == nullptr) return;
    line_.clear();
    AppendExactText(line_, t_s);
    line_ += ',' + std::to_string(seq) + (lost ? ",1" : ",0");
    for (const auto values : {y, u, d, x}) {
      for (double v : values) {
        line_ += ',';
        AppendExactText(line_, v);
      }
    }
    line_ += '\n';
    std::fwrite(line_.data(), 1, line_.size(), file_);
  }

 private:
  std::FILE* file_ = nullptr;
  std::string line_;  // one row's text, its capacity kept from row to row
};

}  // namespace rotorlab::sim
