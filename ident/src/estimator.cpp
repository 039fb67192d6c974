#include "rotorlab/ident/estimator.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "rotorlab/plants/deployment_plant.hpp"
#include "rotorlab/plants/plant_factory.hpp"
#include "rotorlab/plants/quadrotor_stand.hpp"
#include "rotorlab/plants/trms.hpp"

namespace rotorlab::ident {
namespace {

namespace trms = plants::trms;
namespace quad = plants::quadrotor;
namespace stand = plants::quadrotor::stand;

// The plants that can be estimated: each one's equations on the scalar type T (the simulator's own
// templates), the table of parameters it may estimate, and where a recording's first state comes
// from. Inputs and outputs are in the plant's order.
struct TbModel {
  static constexpr size_t kStates = trms::kNumStates, kInputs = trms::kNumInputs, kOutputs = trms::kNumOutputs;
  using Params = trms::TbParams;
  template <typename T>
  using Coefficients = trms::TbCoefficients<T>;
  static constexpr const auto& kFields = trms::kTbFields;
  Params base;

  template <typename T>
  void Derivative(const T* x, const double* u, T* xdot, const Coefficients<T>& c) const {
    trms::DerivativeTBOf(x, u, nullptr, xdot, base, c, plants::kSimulation);
  }
  template <typename T>
  void Output(const T* x, T* y, const Coefficients<T>& /*c*/) const {
    y[trms::kAzOut] = x[trms::kAz];
    y[trms::kElOut] = x[trms::kEl] + base.elevation_offset_rad;
  }
  // Each output's rate state, for the first guesses (-1: none).
  static constexpr std::array<int, kOutputs> kRateStates{trms::kAzRate, trms::kElRate};
  // The drives start at the first inputs (the positions are placed from the outputs).
  static void Start(double* x, const Recording& rec) {
    x[trms::kMainDrive] = rec.u[trms::kMain][0];
    x[trms::kTailDrive] = rec.u[trms::kTail][0];
  }
};

struct StandModel {
  static constexpr size_t kStates = stand::kNumStates, kInputs = stand::kNumInputs, kOutputs = stand::kNumOutputs;
  using Params = plants::quadrotor::QuadParams;
  template <typename T>
  using Coefficients = stand::StandCoefficients<T>;
  static constexpr const auto& kFields = stand::kStandFields;
  Params base;

  template <typename T>
  void Derivative(const T* x, const double* u, T* xdot, const Coefficients<T>& c) const {
    stand::DerivativeStandOf(x, u, xdot, base, c, plants::kSimulation);
  }
  template <typename T>
  void Output(const T* x, T* y, const Coefficients<T>& c) const {
    stand::StandOutputOf(x, y, c);
  }
  static constexpr std::array<int, kOutputs> kRateStates{-1, -1, -1};
  static void Start(double* /*x*/, const Recording& /*rec*/) {}  // the speed is placed from its output
};

struct QuadModel {
  static constexpr size_t kStates = quad::kNumStates, kInputs = quad::kNumRotors, kOutputs = quad::kNumOutputs;
  using Params = quad::QuadParams;
  template <typename T>
  using Coefficients = quad::QuadCoefficients<T>;
  static constexpr const auto& kFields = quad::kQuadFields;
  Params base;

  template <typename T>
  void Derivative(const T* x, const double* u, T* xdot, const Coefficients<T>& c) const {
    quad::DerivativeQuadOf(x, u, nullptr, xdot, base, c, plants::kSimulation);
  }
  template <typename T>
  void Output(const T* x, T* y, const Coefficients<T>& /*c*/) const {
    for (size_t i = 0; i < kOutputs; ++i) y[i] = x[i];  // the pose
  }
  static constexpr std::array<int, kOutputs> kRateStates{quad::kXRate, quad::kYRate, quad::kZRate, quad::kRollRate, quad::kPitchRate, quad::kYawRate};
  // The rotors start at the first commands (the pose is placed from the outputs).
  static void Start(double* x, const Recording& rec) {
    for (size_t i = 0; i < quad::kNumRotors; ++i) x[quad::kW1 + i] = rec.u[i][0];
  }
};

// A plant model with some of its parameters scaled, integrated as the simulator does (RK4 substeps
// of sim.step_s over each sample period, the input held).
template <class M>
struct Model {
  static constexpr size_t kStates = M::kStates, kInputs = M::kInputs, kOutputs = M::kOutputs;
  template <typename T>
  using State = std::array<T, kStates>;
  M plant;
  std::vector<size_t> fields;  // M::kFields indices of the estimated parameters
  int substeps = 1;
  double h_s = 0.001;

  template <typename T>
  typename M::template Coefficients<T> Coefficients(const T* scale) const {
    auto c = plants::ValuesOf<T>(M::kFields, plant.base);
    for (size_t i = 0; i < fields.size(); ++i) c[fields[i]] = c[fields[i]] * scale[i];
    return c;
  }
  // One sample period with the input u held.
  template <typename T>
  void Advance(const typename M::template Coefficients<T>& c, State<T>& x, const double* u) const {
    State<T> k1, k2, k3, k4, tmp;
    auto f = [&](const State<T>& at, State<T>& dx) { plant.Derivative(at.data(), u, dx.data(), c); };
    const T h(h_s);
    for (int s = 0; s < substeps; ++s) {
      f(x, k1);
      for (size_t i = 0; i < kStates; ++i) tmp[i] = x[i] + 0.5 * h * k1[i];
      f(tmp, k2);
      for (size_t i = 0; i < kStates; ++i) tmp[i] = x[i] + 0.5 * h * k2[i];
      f(tmp, k3);
      for (size_t i = 0; i < kStates; ++i) tmp[i] = x[i] + h * k3[i];
      f(tmp, k4);
      for (size_t i = 0; i < kStates; ++i) x[i] = x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
  }
  template <typename T>
  void Output(const typename M::template Coefficients<T>& c, const State<T>& x, T* y) const {
    plant.Output(x.data(), y, c);
  }
  // The recorded inputs at sample k.
  static std::array<double, kInputs> Inputs(const Recording& rec, size_t k) {
    std::array<double, kInputs> u;
    for (size_t i = 0; i < kInputs; ++i) u[i] = rec.u[i][k];
    return u;
  }
};

struct Segment {
  const Recording* rec = nullptr;
  size_t begin = 0, end = 0;  // samples [begin, end)
  bool has_next = false;      // the next segment continues this one (the same recording)
};

// What one segment costs: its weighted output errors every `stride` samples and, if another
// segment follows, the defect between where this one ends and where that one starts.
template <class M>
struct SegmentCost {
  static constexpr size_t kStates = M::kStates, kOutputs = M::kOutputs;
  const Model<M>* model;
  Segment seg;
  size_t stride;
  const std::array<double, kOutputs>* weight;  // 1/σ per output, updated between passes
  double continuity_weight;

  template <typename T>
  bool operator()(T const* const* blocks, T* residuals) const {
    const T* scale = blocks[0];
    typename Model<M>::template State<T> x;
    for (size_t i = 0; i < kStates; ++i) x[i] = blocks[1][i];
    const auto c = model->Coefficients(scale);
    size_t r = 0;
    for (size_t k = seg.begin; k < seg.end; ++k) {
      if ((k - seg.begin) % stride == 0) {
        T y[kOutputs];
        model->Output(c, x, y);
        for (size_t o = 0; o < kOutputs; ++o) residuals[r++] = (y[o] - seg.rec->y[o][k]) * (*weight)[o];
      }
      if (k + 1 < seg.end || seg.has_next) model->Advance(c, x, Model<M>::Inputs(*seg.rec, k).data());
    }
    if (seg.has_next) {
      for (size_t i = 0; i < kStates; ++i) residuals[r++] = (x[i] - blocks[2][i]) * continuity_weight;
    }
    return true;
  }
  [[nodiscard]] size_t output_residuals() const { return kOutputs * ((seg.end - seg.begin + stride - 1) / stride); }
};

// Segments of `segment_samples` (the last one of a recording takes the remainder if it is at least
// half a segment, else joins the one before).
std::vector<Segment> Cut(const Recording& rec, size_t segment_samples) {
  std::vector<Segment> out;
  for (size_t begin = 0; begin < rec.samples();) {
    size_t end = std::min(rec.samples(), begin + segment_samples);
    if (rec.samples() - end < segment_samples / 2) end = rec.samples();
    out.push_back({&rec, begin, end, end < rec.samples()});
    begin = end;
  }
  return out;
}

// The least-squares slope of output o over samples [lo, hi] [output units/s].
double Slope(const Recording& rec, size_t o, size_t lo, size_t hi) {
  const double n = static_cast<double>(hi - lo + 1), k_mean = 0.5 * static_cast<double>(lo + hi);
  double y_mean = 0.0;
  for (size_t k = lo; k <= hi; ++k) y_mean += rec.y[o][k] / n;
  double num = 0.0, den = 0.0;
  for (size_t k = lo; k <= hi; ++k) {
    num += (static_cast<double>(k) - k_mean) * (rec.y[o][k] - y_mean);
    den += (static_cast<double>(k) - k_mean) * (static_cast<double>(k) - k_mean);
  }
  return den > 0.0 ? num / den / rec.period_s : 0.0;
}

// Half the window of the first guesses' rates [s]: wider than a slow sensor's hold (the sonar's
// 67 ms), whose steps a central difference over a few samples reads as a velocity.
constexpr double kRateWindowS = 0.1;

// A first guess of every segment's initial state: the model with the deployment's values runs
// through the recording, and at each segment's start the measured outputs place the state (the
// plant's PlaceAt) and each output's rate state is its slope over ±kRateWindowS. An
// unstable plant (the quadrotor) needs the rates: from rest, 2 s of it open loop diverge too far
// for the solver to come back.
template <class M>
std::vector<typename Model<M>::template State<double>> InitialGuesses(const Model<M>& model, const plants::Plant& plant, const std::vector<Segment>& segments) {
  constexpr size_t kStates = M::kStates, kOutputs = M::kOutputs;
  std::vector<typename Model<M>::template State<double>> out;
  const std::vector<double> nominal(model.fields.size(), 1.0);
  const auto c = model.Coefficients(nominal.data());
  typename Model<M>::template State<double> x{};
  const Recording* current = nullptr;
  size_t k_at = 0;
  for (const Segment& s : segments) {
    const Recording& rec = *s.rec;
    if (current != &rec) {
      x.fill(0.0);
      M::Start(x.data(), rec);
      current = &rec;
      k_at = 0;
    }
    for (; k_at < s.begin; ++k_at) model.Advance(c, x, Model<M>::Inputs(rec, k_at).data());
    double y[kOutputs];
    for (size_t o = 0; o < kOutputs; ++o) y[o] = rec.y[o][s.begin];
    plant.PlaceAt(std::span<const double>(y, kOutputs), std::span<double>(x.data(), kStates));
    const size_t half = std::max<size_t>(5, static_cast<size_t>(std::lround(kRateWindowS / rec.period_s)));
    const size_t lo = s.begin >= half ? s.begin - half : 0, hi = std::min(rec.samples() - 1, s.begin + half);
    for (size_t o = 0; o < kOutputs; ++o) {
      if (M::kRateStates[o] >= 0) x[static_cast<size_t>(M::kRateStates[o])] = Slope(rec, o, lo, hi);
    }
    out.push_back(x);
  }
  return out;
}

// Every segment simulated from its (estimated) initial state with the scales: the outputs at every
// sample, per recording.
template <class M>
std::vector<Simulated> Simulate(const Model<M>& model, const std::vector<Segment>& segments,
                                const std::vector<typename Model<M>::template State<double>>& x0, const double* scale) {
  constexpr size_t kOutputs = M::kOutputs;
  std::vector<Simulated> out;
  const auto c = model.Coefficients(scale);
  for (size_t i = 0; i < segments.size(); ++i) {
    const Segment& s = segments[i];
    if (out.empty() || out.back().path != s.rec->path || s.begin == 0) {
      Simulated sim;
      sim.path = s.rec->path;
      sim.measured.assign(kOutputs, {});
      sim.simulated.assign(kOutputs, {});
      out.push_back(std::move(sim));
    }
    Simulated& sim = out.back();
    auto x = x0[i];
    for (size_t k = s.begin; k < s.end; ++k) {
      double y[kOutputs];
      model.Output(c, x, y);
      sim.t_s.push_back(s.rec->t_s[k]);
      for (size_t o = 0; o < kOutputs; ++o) {
        sim.measured[o].push_back(s.rec->y[o][k]);
        sim.simulated[o].push_back(y[o]);
      }
      model.Advance(c, x, Model<M>::Inputs(*s.rec, k).data());
    }
  }
  return out;
}

std::vector<double> Fits(const std::vector<Simulated>& sims, size_t outputs) {
  std::vector<double> fits;
  for (size_t o = 0; o < outputs; ++o) {
    std::vector<double> measured, simulated;
    for (const auto& s : sims) {
      measured.insert(measured.end(), s.measured[o].begin(), s.measured[o].end());
      simulated.insert(simulated.end(), s.simulated[o].begin(), s.simulated[o].end());
    }
    fits.push_back(FitPercent(measured, simulated));
  }
  return fits;
}

class Progress final : public ceres::IterationCallback {
 public:
  explicit Progress(const char* what) : what_(what) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    std::fprintf(stderr, "identify: %s, iteration %d: cost %.6g (change %.3g), gradient %.3g\n", what_, s.iteration, s.cost, s.cost_change, s.gradient_max_norm);
    return ceres::SOLVER_CONTINUE;
  }

 private:
  const char* what_;
};

// One least-squares problem over a set of recordings: the scales (shared) and every segment's
// initial state.
template <class M>
struct Shooting {
  std::vector<Segment> segments;
  std::vector<typename Model<M>::template State<double>> x0;
  std::vector<SegmentCost<M>*> costs;  // owned by their cost functions, which the problem owns
  std::unique_ptr<ceres::Problem> problem;
  size_t output_residuals = 0;
};

template <class M>
Shooting<M> Build(const Model<M>& model, const plants::Plant& plant, const std::vector<Recording>& runs, size_t segment_samples, size_t stride,
                  const std::array<double, M::kOutputs>* weight, const double* continuity_weight, std::vector<double>& scale) {
  constexpr size_t kStates = M::kStates;
  Shooting<M> s;
  for (const Recording& r : runs) {
    const auto cut = Cut(r, segment_samples);
    s.segments.insert(s.segments.end(), cut.begin(), cut.end());
  }
  s.x0 = InitialGuesses(model, plant, s.segments);
  ceres::Problem::Options po;
  s.problem = std::make_unique<ceres::Problem>(po);
  if (!scale.empty()) s.problem->AddParameterBlock(scale.data(), static_cast<int>(scale.size()));
  for (size_t i = 0; i < s.segments.size(); ++i) {
    auto* functor = new SegmentCost<M>{&model, s.segments[i], stride, weight, *continuity_weight};
    s.costs.push_back(functor);
    auto* cost = new ceres::DynamicAutoDiffCostFunction<SegmentCost<M>, 16>(functor);
    cost->AddParameterBlock(static_cast<int>(std::max<size_t>(scale.size(), 1)));
    cost->AddParameterBlock(static_cast<int>(kStates));
    if (s.segments[i].has_next) cost->AddParameterBlock(static_cast<int>(kStates));
    const size_t n = functor->output_residuals() + (s.segments[i].has_next ? kStates : 0);
    cost->SetNumResiduals(static_cast<int>(n));
    s.output_residuals += functor->output_residuals();
    std::vector<double*> blocks{scale.data(), s.x0[i].data()};
    if (s.segments[i].has_next) blocks.push_back(s.x0[i + 1].data());
    s.problem->AddResidualBlock(cost, nullptr, blocks);
  }
  return s;
}

ceres::Solver::Summary Solve(ceres::Problem& problem, const EstimatorOptions& options, const char* what) {
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.max_num_iterations = options.max_iterations;
  so.function_tolerance = 1e-12;
  so.parameter_tolerance = 1e-12;
  so.gradient_tolerance = 1e-14;
  so.num_threads = 2;
  Progress progress(what);
  if (options.progress) so.callbacks.push_back(&progress);
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  if (!summary.IsSolutionUsable()) throw std::runtime_error("the solver failed (" + summary.message + ")");
  return summary;
}

// RMS of each output's residual over the estimation segments (for the next pass' σ).
template <size_t kOutputs>
std::array<double, kOutputs> ResidualRms(const std::vector<Simulated>& sims) {
  std::array<double, kOutputs> rms{};
  for (size_t o = 0; o < kOutputs; ++o) {
    double sum = 0.0;
    size_t n = 0;
    for (const auto& s : sims) {
      for (size_t k = 0; k < s.measured[o].size(); ++k, ++n) sum += (s.measured[o][k] - s.simulated[o][k]) * (s.measured[o][k] - s.simulated[o][k]);
    }
    rms[o] = std::sqrt(sum / static_cast<double>(std::max<size_t>(n, 1)));
  }
  return rms;
}

// The estimation for one plant model M, whose parameter values are `base`.
template <class M>
IdentifyResult IdentifyWith(const typename M::Params& base, const plants::Plant& plant, const config::Deployment& deployment,
                            const std::vector<Recording>& estimation, const std::vector<Recording>& validation, const EstimatorOptions& options) {
  constexpr size_t kStates = M::kStates, kInputs = M::kInputs, kOutputs = M::kOutputs;
  Model<M> model;
  model.plant.base = base;
  for (const std::string& name : options.parameters) {
    const auto* f = std::find_if(M::kFields.begin(), M::kFields.end(), [&](const auto& p) { return p.name == name; });
    if (f == M::kFields.end()) {
      std::string known;
      for (const auto& p : M::kFields) known += (known.empty() ? "" : ", ") + std::string(p.name);
      const auto all = plants::BuildPlant(deployment.rig.plant, deployment.plant).parameters;
      if (std::any_of(all.begin(), all.end(), [&](const plants::ParameterValue& p) { return p.name == name; })) {
        throw std::invalid_argument("'" + name + "' is a parameter of " + deployment.rig.plant + ", but the equations of the " +
                                    std::string(plant.description()) + " do not use it (they use " + known + ")");
      }
      throw std::invalid_argument("" + deployment.rig.plant + " has no parameter '" + name + "' (" + known + ")");
    }
    const auto index = static_cast<size_t>(f - M::kFields.begin());
    if (std::find(model.fields.begin(), model.fields.end(), index) != model.fields.end()) throw std::invalid_argument("'" + name + "' named twice");
    if (base.*(f->member) == 0.0) throw std::invalid_argument("'" + name + "' is 0 in the deployment: it cannot be estimated as a scale");
    model.fields.push_back(index);
  }
  const double period_s = 1.0 / deployment.executive.rate_hz;
  for (const auto* runs : {&estimation, &validation}) {
    for (const Recording& r : *runs) {
      if (std::abs(r.period_s - period_s) > 1e-3 * period_s) {
        throw std::invalid_argument("" + r.path + " is sampled every " + std::to_string(r.period_s) + " s, the deployment runs at " +
                                    std::to_string(deployment.executive.rate_hz) + " Hz");
      }
    }
  }
  model.substeps = std::max(1, static_cast<int>(std::lround(period_s / deployment.sim.step_s)));
  model.h_s = period_s / model.substeps;
  const size_t segment_samples = std::max<size_t>(20, static_cast<size_t>(std::lround(options.segment_s / period_s)));
  const size_t stride = std::max<size_t>(1, static_cast<size_t>(std::floor(1.0 / (options.residual_rate_hz * period_s))));

  // Pass 1 weighs each output by its spread, pass 2 by its residual's RMS from pass 1, so that the
  // residuals are in units of their own noise and the covariance's scale is theirs.
  std::array<double, kOutputs> weight{};
  for (size_t o = 0; o < kOutputs; ++o) {
    double mean = 0, sq = 0;
    size_t n = 0;
    for (const auto& r : estimation) {
      for (double v : r.y[o]) {
        mean += v;
        sq += v * v;
        ++n;
      }
    }
    mean /= static_cast<double>(n);
    weight[o] = 1.0 / std::max(1e-6, std::sqrt(std::max(0.0, sq / static_cast<double>(n) - mean * mean)));
  }
  double continuity = 0.0;
  std::vector<double> scale(model.fields.size(), 1.0);
  Shooting<M> est = Build(model, plant, estimation, segment_samples, stride, &weight, &continuity, scale);
  for (size_t i = 0; i < scale.size(); ++i) {
    est.problem->SetParameterLowerBound(scale.data(), static_cast<int>(i), options.scale_min);
    est.problem->SetParameterUpperBound(scale.data(), static_cast<int>(i), options.scale_max);
  }
  IdentifyResult result;
  ceres::Solver::Summary summary;
  for (int pass = 0; pass < 2; ++pass) {
    continuity = 100.0 * *std::max_element(weight.begin(), weight.end());
    for (SegmentCost<M>* c : est.costs) c->continuity_weight = continuity;
    summary = Solve(*est.problem, options, pass == 0 ? "pass 1 (outputs weighed by their spread)" : "pass 2 (by their residuals)");
    result.iterations += static_cast<int>(summary.iterations.size());
    const auto rms = ResidualRms<kOutputs>(Simulate(model, est.segments, est.x0, scale.data()));
    for (size_t o = 0; o < kOutputs; ++o) weight[o] = 1.0 / std::max(1e-9, rms[o]);
  }
  result.converged = summary.termination_type == ceres::CONVERGENCE;
  // The weights were updated after pass 2: the residual variance at the optimum, in pass 2's units.
  double sum_sq = 0.0;
  std::vector<double> residuals;
  est.problem->Evaluate(ceres::Problem::EvaluateOptions(), nullptr, &residuals, nullptr, nullptr);
  // Only the output errors count toward the noise variance (the defects are ~0 at the optimum).
  size_t at = 0, counted = 0;
  for (size_t i = 0; i < est.costs.size(); ++i) {
    const size_t n_out = est.costs[i]->output_residuals();
    for (size_t r = 0; r < n_out; ++r, ++counted) sum_sq += residuals[at + r] * residuals[at + r];
    at += n_out + (est.segments[i].has_next ? kStates : 0);
  }
  const size_t free_parameters = scale.size() + kStates * est.segments.size();
  const double variance = sum_sq / static_cast<double>(std::max<size_t>(counted > free_parameters ? counted - free_parameters : 1, 1));

  ceres::Covariance::Options co;
  co.algorithm_type = ceres::SPARSE_QR;
  co.num_threads = 2;
  ceres::Covariance covariance(co);
  std::vector<std::pair<const double*, const double*>> blocks{{scale.data(), scale.data()}};
  if (!covariance.Compute(blocks, est.problem.get())) {
    throw std::runtime_error("the parameters are not identifiable from these runs (the Jacobian is rank deficient): excite the plant more, "
                             "or estimate fewer parameters");
  }
  std::vector<double> cov(scale.size() * scale.size());
  covariance.GetCovarianceBlock(scale.data(), scale.data(), cov.data());

  result.plant = std::string(plant.description());
  for (auto n : plant.input_names()) result.inputs.emplace_back(n);
  for (auto n : plant.output_names()) result.outputs.emplace_back(n);
  for (size_t i = 0; i < scale.size(); ++i) {
    const auto& f = M::kFields[model.fields[i]];
    ParameterEstimate p;
    p.name = std::string(f.name);
    p.unit = std::string(f.unit);
    p.nominal = base.*(f.member);
    p.scale = scale[i];
    p.value = p.nominal * scale[i];
    p.stderr_value = std::abs(p.nominal) * std::sqrt(std::max(0.0, variance * cov[i * scale.size() + i]));
    p.ci95_lo = p.value - 1.959963984540054 * p.stderr_value;
    p.ci95_hi = p.value + 1.959963984540054 * p.stderr_value;
    result.parameters.push_back(p);
  }
  result.segments = est.segments.size();
  result.residuals = counted;
  result.residual_period_s = static_cast<double>(stride) * period_s;
  result.estimation = Simulate(model, est.segments, est.x0, scale.data());
  result.fit_percent = Fits(result.estimation, kOutputs);

  // The residual tests at the residual rate, over the estimation segments end to end.
  for (size_t o = 0; o < kOutputs; ++o) {
    std::vector<double> e;
    std::vector<std::vector<double>> u(kInputs);
    for (const Segment& s : est.segments) {
      // One simulated series per recording, in the recordings' order, its segments end to end
      // from sample 0: a segment's sample k is the series' sample k.
      const Simulated& sim = result.estimation[static_cast<size_t>(s.rec - estimation.data())];
      for (size_t k = s.begin; k < s.end; k += stride) {
        e.push_back(sim.measured[o][k] - sim.simulated[o][k]);
        for (size_t j = 0; j < kInputs; ++j) u[j].push_back(s.rec->u[j][k]);
      }
    }
    OutputTests t;
    t.whiteness = Whiteness(e, options.max_lag);
    t.ljung_box = LjungBoxTest(e, options.max_lag);
    for (size_t j = 0; j < kInputs; ++j) t.cross.push_back(CrossCorrelation(e, u[j], options.max_lag));
    result.tests.push_back(std::move(t));
  }

  if (!validation.empty()) {
    // The held-out runs: only their segments' initial states are estimated, the parameters held.
    std::array<double, kOutputs> val_weight = weight;
    double val_continuity = 100.0 * *std::max_element(val_weight.begin(), val_weight.end());
    Shooting<M> val = Build(model, plant, validation, segment_samples, stride, &val_weight, &val_continuity, scale);
    val.problem->SetParameterBlockConstant(scale.data());
    (void)Solve(*val.problem, options, "validation (initial states only)");
    result.validation = Simulate(model, val.segments, val.x0, scale.data());
    result.validation_fit_percent = Fits(result.validation, kOutputs);
  }
  return result;
}

}  // namespace

namespace {

// Calls f with the plant's model for estimation (a default-constructed M whose base is the plant's
// parameters); refuses a plant that has none.
template <class F>
auto WithModel(const config::Deployment& deployment, const plants::Plant& plant, F&& f) {
  if (const auto* tb = dynamic_cast<const trms::TrmsTB*>(&plant)) return f(TbModel{tb->params()});
  if (const auto* st = dynamic_cast<const stand::ThrustStand*>(&plant)) return f(StandModel{st->params()});
  if (const auto* q = dynamic_cast<const quad::Quadrotor*>(&plant)) return f(QuadModel{q->params()});
  throw std::invalid_argument(deployment.rig.plant + " (" + std::string(plant.description()) +
                              ") has no model for estimation yet; the TRMS T-B and the quadrotor (in flight and on its thrust stand) have (docs/identification.md)");
}

}  // namespace

std::vector<std::string> EstimableParameters(const config::Deployment& deployment) {
  const auto plant = plants::MakeDeploymentPlant(deployment);
  return WithModel(deployment, *plant, [](const auto& model) {
    std::vector<std::string> out;
    for (const auto& f : std::decay_t<decltype(model)>::kFields) out.emplace_back(f.name);
    return out;
  });
}

IdentifyResult Identify(const config::Deployment& deployment, const std::vector<Recording>& estimation, const std::vector<Recording>& validation,
                        const EstimatorOptions& options) {
  const auto plant = plants::MakeDeploymentPlant(deployment);
  if (options.parameters.empty()) throw std::invalid_argument("name at least one parameter (--params)");
  if (estimation.empty()) throw std::invalid_argument("no recording to estimate from");
  return WithModel(deployment, *plant, [&](const auto& model) {
    return IdentifyWith<std::decay_t<decltype(model)>>(model.base, *plant, deployment, estimation, validation, options);
  });
}

}  // namespace rotorlab::ident
