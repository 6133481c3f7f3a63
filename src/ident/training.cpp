#include "anpc/ident/training.hpp"

#include "anpc/ident/sensitivity.hpp"
#include "anpc/ident/torque_history.hpp"
#include "anpc/training/training.hpp"

#include <Eigen/Cholesky>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace anpc::ident {

std::string_view to_string(Optimizer optimizer) {
  switch (optimizer) {
    case Optimizer::GradientDescent:
      return "gradient_descent";
    case Optimizer::Adam:
      return "adam";
    case Optimizer::LevenbergMarquardt:
      return "levenberg_marquardt";
  }
  return "unknown";
}

TrainingSettings TrainingSettings::adam() {
  TrainingSettings s;
  s.optimizer = Optimizer::Adam;
  s.series_parallel = {300, 3e-3, 3e-4, 0, 25};
  s.parallel = {400, 1e-3, 1e-5, 0, 25};
  return s;
}

TrainingSettings TrainingSettings::paper() {
  TrainingSettings s;
  s.form = ModelForm::Paper;
  s.hidden = 6;
  s.direct_input_output = false;
  s.least_squares_initialisation = false;
  s.optimizer = Optimizer::GradientDescent;
  s.series_parallel = {3244, 0.1, 0.1, 0, 100};
  s.parallel = {3538 - 3244, 0.1, 0.1, 0, 100};
  return s;
}

void TrainingSettings::validate() const {
  const auto fail = [](const std::string& what) {
    throw std::invalid_argument("training settings: " + what);
  };
  if (hidden < 1) fail("hidden must be >= 1");
  if (torque_history < 0 || torque_history > kMaxTorqueHistory) {
    fail("torque_history must be 0 (chosen from the data) or in [1, " +
         std::to_string(kMaxTorqueHistory) + "]");
  }
  for (const PhaseSettings* p : {&series_parallel, &parallel}) {
    if (p->epochs < 0) fail("epochs must be >= 0");
    if (!(p->learning_rate > 0.0 && p->final_learning_rate > 0.0) ||
        !std::isfinite(p->learning_rate) || !std::isfinite(p->final_learning_rate)) {
      fail("learning rates must be finite and > 0");
    }
    if (p->patience < 0 || p->validation_every < 1) {
      fail("patience must be >= 0 and validation_every >= 1");
    }
  }
  if (parallel_window < 1) fail("parallel_window must be >= 1");
  if (!(gradient_clip > 0.0)) fail("gradient_clip must be > 0");
  if (!rollout.pose_weights.allFinite() || (rollout.pose_weights.array() < 0.0).any() ||
      !(rollout.parallel_output_weight >= 0.0)) {
    fail("rollout weights must be finite and >= 0");
  }
}

namespace {

// The output layer enters the series-parallel loss linearly: solve for W, Wb (and D) by ridge
// least squares on the hidden outputs of the present first layer.
void initialise_output_layer(IdentifierModel& model, const PreparedSet& set, Rollout& rollout) {
  nn::ElmanNetwork& net = model.network;
  const Eigen::Index n = set.samples();
  rollout.run(model, set, 0, n, Configuration::SeriesParallel, Eigen::VectorXd::Zero(net.hidden()));
  const Eigen::Index nh = net.hidden(), ni = net.inputs();
  const bool direct = net.topology().direct_input_output;
  const Eigen::Index nf = nh + 1 + (direct ? ni : 0);
  Eigen::MatrixXd features(nf, n);
  features.topRows(nh) = rollout.hidden_outputs();
  features.row(nh).setOnes();
  if (direct) features.bottomRows(ni) = rollout.scaled_inputs();
  Eigen::MatrixXd targets(kOutputs, n);
  for (Eigen::Index k = 0; k < n; ++k) {
    targets.col(k) =
        (set.target.col(k) - model.scaling.output_offset).cwiseQuotient(model.scaling.output_scale);
  }
  Eigen::MatrixXd normal = features * features.transpose();
  normal.diagonal().array() += 1e-9 * static_cast<double>(n);
  const Eigen::MatrixXd solution = normal.ldlt().solve(features * targets.transpose());  // nf x 3
  net.W() = solution.topRows(nh).transpose();
  net.Wb() = solution.row(nh).transpose();
  if (direct) net.D() = solution.bottomRows(ni).transpose();
}

// Loss (and gradient) of a configuration over a whole set: one run in series-parallel; in
// parallel, runs of `window` samples from measured states and series-parallel contexts,
// averaged.
class SetLoss {
 public:
  SetLoss(const IdentifierModel& model, const PreparedSet& set, Eigen::Index window,
          const RolloutSettings& rs)
      : set_(set),
        window_(window),
        rollout_(model, set.samples(), rs),
        gradient_(Eigen::VectorXd::Zero(model.network.parameter_count())) {}

  double operator()(const IdentifierModel& model, Configuration c, Eigen::VectorXd* gradient) {
    const Eigen::Index n = set_.samples();
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.network.hidden());
    if (c == Configuration::SeriesParallel) {
      return rollout_.run(model, set_, 0, n, c, zero, gradient);
    }
    contexts_ = rollout_.series_parallel_contexts(model, set_);
    if (gradient) gradient->setZero(model.network.parameter_count());
    double loss = 0.0;
    int windows = 0;
    for (Eigen::Index begin = 0; begin < n; begin += window_) {
      const Eigen::Index steps = std::min(window_, n - begin);
      loss += rollout_.run(model, set_, begin, steps, c, contexts_.col(begin),
                           gradient ? &gradient_ : nullptr);
      if (gradient) *gradient += gradient_;
      ++windows;
    }
    if (gradient) *gradient /= windows;
    return loss / windows;
  }

 private:
  const PreparedSet& set_;
  Eigen::Index window_;
  Rollout rollout_;
  Eigen::MatrixXd contexts_;
  Eigen::VectorXd gradient_;
};

// Levenberg-Marquardt on the residuals of the phase (Marquardt's scaling of the damping by the
// diagonal of J^T J). One epoch is one accepted step; it ends early when no damping up to
// 1e8 times the present lowers the cost. Keeps the weights of the best validation loss.
int run_levenberg_marquardt(IdentifierModel& model, const TrainingSettings& s,
                            const PhaseSettings& p, TrainingPhase phase, const PreparedSet& set,
                            SetLoss& validation_loss, const ProgressCallback& progress,
                            double& final_training_loss, double& best_validation) {
  const Configuration c = phase == TrainingPhase::SeriesParallel ? Configuration::SeriesParallel
                                                                 : Configuration::Parallel;
  const Eigen::Vector3d& w = s.rollout.pose_weights;
  Eigen::VectorXd r, r_try;
  Eigen::MatrixXd jacobian;
  residuals(model, set, c, s.parallel_window, w, r, &jacobian);
  double cost = 0.5 * r.squaredNorm();
  training::EarlyStopping stopping(model.network.parameters(), validation_loss(model, c, nullptr),
                                   p.patience);
  double damping = p.learning_rate;
  int epoch = 0;
  const Eigen::Index np = model.network.parameter_count();
  Eigen::MatrixXd normal(np, np);
  for (; epoch < p.epochs; ++epoch) {
    normal.setZero();
    normal.selfadjointView<Eigen::Lower>().rankUpdate(jacobian.transpose());
    normal = normal.selfadjointView<Eigen::Lower>();
    const Eigen::VectorXd gradient = jacobian.transpose() * r;
    const Eigen::VectorXd diagonal =
        normal.diagonal().cwiseMax(1e-12 * normal.diagonal().maxCoeff());
    const Eigen::VectorXd start = model.network.parameters();
    bool accepted = false;
    for (int attempt = 0; attempt < 24 && !accepted; ++attempt) {
      Eigen::MatrixXd damped = normal;
      damped.diagonal() += damping * diagonal;
      const Eigen::VectorXd delta = damped.ldlt().solve(-gradient);
      model.network.set_parameters(start + delta);
      residuals(model, set, c, s.parallel_window, w, r_try, nullptr);
      const double cost_try = 0.5 * r_try.squaredNorm();
      if (std::isfinite(cost_try) && cost_try < cost) {
        accepted = true;
        cost = cost_try;
        damping = std::max(damping / 3.0, 1e-12);
      } else {
        damping *= 4.0;
      }
    }
    if (!accepted) {
      model.network.set_parameters(start);
      break;
    }
    residuals(model, set, c, s.parallel_window, w, r, &jacobian);
    final_training_loss = cost;
    if (training::validation_due(epoch + 1, p.epochs, p.validation_every)) {
      const double latest = validation_loss(model, c, nullptr);
      const bool stop = stopping.check(model.network.parameters(), latest);
      if (progress) progress({phase, epoch + 1, p.epochs, cost, latest});
      if (stop) {
        ++epoch;
        break;
      }
    }
  }
  // A final check, so that the last steps count even between validation checks.
  (void)stopping.check(model.network.parameters(), validation_loss(model, c, nullptr));
  model.network.set_parameters(stopping.best_parameters());
  best_validation = stopping.best_loss();
  residuals(model, set, c, s.parallel_window, w, r, nullptr);
  final_training_loss = 0.5 * r.squaredNorm();
  return epoch;
}

// One phase; returns the epochs run, keeps the weights of the best validation loss.
int run_phase(IdentifierModel& model, const TrainingSettings& s, const PhaseSettings& p,
              TrainingPhase phase, SetLoss& train_loss, SetLoss& validation_loss,
              const ProgressCallback& progress, double& final_training_loss,
              double& best_validation, const PreparedSet& set) {
  if (s.optimizer == Optimizer::LevenbergMarquardt) {
    return run_levenberg_marquardt(model, s, p, phase, set, validation_loss, progress,
                                   final_training_loss, best_validation);
  }
  const Configuration c = phase == TrainingPhase::SeriesParallel ? Configuration::SeriesParallel
                                                                 : Configuration::Parallel;
  training::DescentSettings d;
  d.method = s.optimizer == Optimizer::GradientDescent ? training::Method::GradientDescent
                                                       : training::Method::Adam;
  d.epochs = p.epochs;
  d.learning_rate = {p.learning_rate, p.final_learning_rate,
                     training::GeometricSchedule::Arithmetic::Power};
  d.gradient_clip = s.gradient_clip;
  d.validation_every = p.validation_every;
  d.patience = p.patience;
  const training::DescentResult r = training::descend(
      model.network.mutable_parameters(),
      [&](Eigen::VectorXd* gradient) { return train_loss(model, c, gradient); },
      [&] { return validation_loss(model, c, nullptr); }, d,
      [&](const training::DescentProgress& q) {
        if (progress) progress({phase, q.epoch, q.epochs, q.training_loss, q.validation_loss});
      });
  final_training_loss = r.final_loss;
  best_validation = r.best_validation_loss;
  return r.epochs;
}

}  // namespace

TrainingResult train(const IdentificationData& training, const IdentificationData& validation,
                     const TrainingSettings& settings, const ProgressCallback& progress) {
  settings.validate();
  if (training.samples() < 2 || validation.samples() < 2) {
    throw std::invalid_argument("train: the training and validation sets need >= 2 samples");
  }
  const auto start = std::chrono::steady_clock::now();
  TrainingResult result;
  IdentifierModel& model = result.model;
  const PreparedSet train_set = prepare(training, settings.form, settings.coordinates);
  const PreparedSet validation_set = prepare(validation, settings.form, settings.coordinates);
  int torque_history = settings.torque_history == 0 ? 1 : settings.torque_history;
  if (settings.torque_history == 0 && settings.form == ModelForm::Increment) {
    result.torque_history_choice = choose_torque_history(train_set, validation_set);
    torque_history = result.torque_history_choice->torque_history;
  }
  model = IdentifierModel::untrained(settings.form, settings.coordinates, settings.hidden,
                                     settings.direct_input_output, training.sample_time_s,
                                     settings.seed, torque_history);
  model.scaling = fit_scaling(train_set, settings.form, torque_history);

  SetLoss train_loss(model, train_set, settings.parallel_window, settings.rollout);
  SetLoss validation_loss(model, validation_set, settings.parallel_window, settings.rollout);
  if (settings.least_squares_initialisation) {
    Rollout rollout(model, train_set.samples(), settings.rollout);
    initialise_output_layer(model, train_set, rollout);
  }

  TrainingRecord& record = model.training;
  record.optimizer = std::string(to_string(settings.optimizer));
  record.seed = settings.seed;
  record.training_samples = training.samples();
  record.validation_samples = validation.samples();
  double best_validation = std::numeric_limits<double>::quiet_NaN();
  result.series_parallel_epochs = run_phase(
      model, settings, settings.series_parallel, TrainingPhase::SeriesParallel, train_loss,
      validation_loss, progress, record.series_parallel_loss, best_validation, train_set);
  result.parallel_epochs =
      run_phase(model, settings, settings.parallel, TrainingPhase::Parallel, train_loss,
                validation_loss, progress, record.parallel_loss, best_validation, train_set);
  record.validation_loss = best_validation;
  record.series_parallel_epochs = result.series_parallel_epochs;
  record.parallel_epochs = result.parallel_epochs;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  record.training_seconds = result.seconds;
  return result;
}

}  // namespace anpc::ident
