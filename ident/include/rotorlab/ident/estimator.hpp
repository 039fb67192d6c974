#pragma once
// Grey-box estimation of a plant's named parameters from recorded runs (docs/identification.md):
// output error with multiple shooting. The runs are cut into segments; each segment's initial
// state is estimated with the parameters, the model (the simulator's own equations, templated on
// the scalar type) integrates the recorded inputs through each segment, and Ceres Solver minimizes
// the weighted output errors plus the defects between one segment's end and the next one's start,
// with derivatives by automatic differentiation. The parameters are estimated as scales of the
// deployment's values, within bounds. Standard errors come from the covariance at the optimum,
// (JᵀJ)⁻¹ scaled by the residual variance; the 95 % interval is ± 1.96 of them.
//
// Plants: the TRMS T-B (plants/trms.hpp) and the quadrotor's thrust stand
// (plants/quadrotor_stand.hpp); others are refused by name.
// Not realtime-safe (a tool).

#include <string>
#include <utility>
#include <vector>

#include "rotorlab/config/deployment.hpp"
#include "rotorlab/ident/recording.hpp"
#include "rotorlab/ident/residual_tests.hpp"

namespace rotorlab::ident {

struct EstimatorOptions {
  std::vector<std::string> parameters;      ///< names of the plant's parameters (`rotorlab plant info`)
  double segment_s = 2.0;                   ///< multiple shooting: the length of a segment [s]
  double scale_min = 0.2, scale_max = 5.0;  ///< bounds on estimate / deployment value
  double residual_rate_hz = 200.0;          ///< output errors at most this often (the model integrates every step)
  size_t max_lag = 25;                      ///< of the correlation tests [samples at the residual rate]
  int max_iterations = 200;
  bool progress = false;                    ///< one line per iteration on stderr
};

struct ParameterEstimate {
  std::string name, unit;
  double nominal = 0.0;  ///< the deployment's value
  double value = 0.0;
  double scale = 1.0;    ///< value / nominal
  double stderr_value = 0.0;
  double ci95_lo = 0.0, ci95_hi = 0.0;
};

struct OutputTests {
  CorrelationTest whiteness;
  LjungBox ljung_box;
  std::vector<CorrelationTest> cross;  ///< with each input, in the plant's order
};

/// Measured and simulated outputs of one recording (each segment from its estimated state), for
/// the fit figures and the plots.
struct Simulated {
  std::string path;
  std::vector<double> t_s;
  std::vector<std::vector<double>> measured, simulated;  ///< [output][sample]
};

struct IdentifyResult {
  std::string plant;
  std::vector<std::string> inputs, outputs;
  std::vector<ParameterEstimate> parameters;
  std::vector<double> fit_percent;             ///< per output, on the estimation data
  std::vector<double> validation_fit_percent;  ///< per output; empty without validation data
  std::vector<OutputTests> tests;              ///< per output, on the estimation data's residuals
  std::vector<Simulated> estimation, validation;
  int iterations = 0;
  bool converged = false;
  size_t residuals = 0, segments = 0;
  double residual_period_s = 0.0;
};

/// The names of the parameters that can be estimated on the deployment's plant, in its model's
/// order. @throws std::invalid_argument for a plant without a model for estimation.
std::vector<std::string> EstimableParameters(const config::Deployment& deployment);

/// @throws std::invalid_argument (an unknown parameter, a plant without a model for estimation, runs
/// at another rate than the deployment's) or std::runtime_error (the solver failed, the parameters
/// are not identifiable from these runs).
IdentifyResult Identify(const config::Deployment& deployment, const std::vector<Recording>& estimation, const std::vector<Recording>& validation,
                        const EstimatorOptions& options);

}  // namespace rotorlab::ident
