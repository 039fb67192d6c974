#pragma once
// A recorded run for identification: the inputs the plant got and the outputs it gave, sample by
// sample, from `rotorlab experiment`'s data.csv (t_s, u_NAME, y_NAME) or a `rotorlab record` CSV
// (t[s], u_NAME[unit], y_NAME[unit]), or the State messages of an MCAP recording (record --format
// mcap, an experiment's run.mcap). The measured outputs (y_), never the simulator's y_true_.
// Not realtime-safe.

#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace rotorlab::ident {

struct Recording {
  std::string path;
  double period_s = 0.0;
  std::vector<double> t_s;
  std::vector<std::vector<double>> u;  ///< [input][sample]
  std::vector<std::vector<double>> y;  ///< [output][sample]
  std::vector<std::vector<double>> r;  ///< [output][sample]: the references, if the file has every r_NAME; else empty
  [[nodiscard]] size_t samples() const noexcept { return t_s.size(); }
};

/// The columns of the plant's inputs and outputs by name (a unit in brackets is ignored). Rows must
/// be evenly spaced: a gap (a lost sample) is refused with its row, as are a missing column and
/// fewer than 100 rows. @throws std::runtime_error naming the file.
Recording ReadRecording(const std::string& path, std::span<const std::string_view> inputs, std::span<const std::string_view> outputs);

}  // namespace rotorlab::ident
