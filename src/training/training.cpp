#include "anpc/training/training.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace anpc::training {

void clip_gradient(Eigen::Ref<Eigen::VectorXd> gradient, double clip) noexcept {
  const double norm = gradient.norm();
  if (norm > clip) gradient *= clip / norm;
}

Optimiser::Optimiser(Method method, Eigen::Index parameters)
    : method_(method),
      m_(Eigen::VectorXd::Zero(parameters)),
      v_(Eigen::VectorXd::Zero(parameters)) {}

void Optimiser::step(Eigen::Ref<Eigen::VectorXd> parameters, const Eigen::VectorXd& gradient,
                     double rate) {
  if (parameters.size() != m_.size() || gradient.size() != m_.size()) {
    throw std::invalid_argument("optimiser: the parameters and the gradient must have " +
                                std::to_string(m_.size()) + " entries");
  }
  ++steps_;
  if (method_ == Method::GradientDescent) {
    parameters -= rate * gradient;
    return;
  }
  constexpr double kBeta1 = 0.9, kBeta2 = 0.999, kEpsilon = 1e-12;
  m_ = kBeta1 * m_ + (1.0 - kBeta1) * gradient;
  v_ = kBeta2 * v_ + (1.0 - kBeta2) * gradient.cwiseAbs2();
  const double c1 = 1.0 - std::pow(kBeta1, static_cast<double>(steps_));
  const double c2 = 1.0 - std::pow(kBeta2, static_cast<double>(steps_));
  parameters.array() -= rate * (m_.array() / c1) / ((v_.array() / c2).sqrt() + kEpsilon);
}

double GeometricSchedule::rate(int epoch, int epochs) const {
  if (epochs <= 1) return initial;
  if (arithmetic == Arithmetic::Power) {
    const double f = static_cast<double>(epoch) / static_cast<double>(epochs - 1);
    return initial * std::pow(final / initial, f);
  }
  const double decay = std::pow(final / initial, 1.0 / (epochs - 1));
  double r = initial;
  for (int e = 0; e < epoch; ++e) r *= decay;
  return r;
}

bool validation_due(int epoch, int epochs, int every) noexcept {
  return epoch % every == 0 || epoch == epochs;
}

EarlyStopping::EarlyStopping(const Eigen::VectorXd& parameters, double validation_loss,
                             int patience)
    : best_(parameters), best_loss_(validation_loss), patience_(patience) {}

bool EarlyStopping::check(const Eigen::Ref<const Eigen::VectorXd>& parameters,
                          double validation_loss) {
  if (std::isfinite(validation_loss) && validation_loss < best_loss_) {
    best_loss_ = validation_loss;
    best_ = parameters;
    checks_without_progress_ = 0;
  } else {
    ++checks_without_progress_;
  }
  return patience_ > 0 && checks_without_progress_ >= patience_;
}

DescentResult descend(Eigen::Ref<Eigen::VectorXd> parameters, const TrainingLoss& training,
                      const ValidationLoss& validation, const DescentSettings& settings,
                      const DescentProgressCallback& progress) {
  if (settings.epochs < 0 || settings.validation_every < 1 || settings.patience < 0) {
    throw std::invalid_argument(
        "descent: epochs and patience must be >= 0 and validation_every >= 1");
  }
  DescentResult result;
  Optimiser optimiser(settings.method, parameters.size());
  Eigen::VectorXd gradient(parameters.size());
  result.initial_validation_loss = validation();
  EarlyStopping stopping(parameters, result.initial_validation_loss, settings.patience);
  for (int epoch = 1; epoch <= settings.epochs; ++epoch) {
    const double loss = training(&gradient);
    if (epoch == 1) result.first_loss = loss;
    if (!std::isfinite(loss) || !gradient.allFinite()) break;
    clip_gradient(gradient, settings.gradient_clip);
    optimiser.step(parameters, gradient, settings.learning_rate.rate(epoch - 1, settings.epochs));
    result.epochs = epoch;
    if (validation_due(epoch, settings.epochs, settings.validation_every)) {
      const double latest = validation();
      const bool stop = stopping.check(parameters, latest);
      if (progress) progress({epoch, settings.epochs, loss, latest});
      if (stop) break;
    }
  }
  parameters = stopping.best_parameters();
  result.best_validation_loss = stopping.best_loss();
  result.final_loss = training(nullptr);
  return result;
}

}  // namespace anpc::training
