#pragma once
// Eigen matrices in the design reports of `rotorlab design --json`: arrays of rows. Not
// realtime-safe (builds strings).

#include <Eigen/Dense>
#include <span>

#include "rotorlab/common/json.hpp"

namespace rotorlab::control {

/// Writes the value only (after a Key): [[row 0], [row 1], …].
inline json::Writer& WriteMatrix(json::Writer& w, const Eigen::MatrixXd& m) {
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rm = m;
  return w.Matrix(std::span<const double>(rm.data(), static_cast<size_t>(rm.size())), static_cast<size_t>(rm.rows()), static_cast<size_t>(rm.cols()));
}

}  // namespace rotorlab::control
