#pragma once
// The feedforward neural controller's multi-layer perceptron (section III.B, eqs. 23-33): one
// bipolar-sigmoid hidden layer and linear outputs,
//
//   h_j = f(sum_i V_ji x_i + Vb_j)          O_k = sum_j W_kj h_j + Wb_k  [+ sum_i D_ki x_i]
//
// (the paper's Vcont, Wcont), with an optional direct linear connection D, off by default. All
// weights live in one flat vector with V(), Vb(), W(), Wb(), D() as views. Stateless: the hidden
// outputs of a pass belong to the caller, who passes them back to take derivatives. Every method
// is allocation-free when vectors are passed as contiguous storage.

#include <Eigen/Core>
#include <cstdint>

namespace anpc::nn {

/// The sizes of the network; the defaults are the paper's 8-11-2.
struct MlpTopology {
  Eigen::Index inputs = 8;
  Eigen::Index hidden = 11;
  Eigen::Index outputs = 2;          ///< (tau_ref1, tau_ref2) in the paper
  bool direct_input_output = false;  ///< adds the linear connection D (outputs x inputs)
  /// Throws std::invalid_argument when a size is not positive.
  void validate() const;
  friend bool operator==(const MlpTopology&, const MlpTopology&) = default;
};

/// Where each block sits in the flat parameter vector (column-major blocks: V, Vb, W, Wb, D).
struct MlpLayout {
  explicit MlpLayout(const MlpTopology& topology);

  Eigen::Index inputs, hidden, outputs;
  Eigen::Index v, vb, w, wb, d;  ///< offsets of the blocks (d == size when D is absent)
  Eigen::Index size;             ///< number of parameters

  [[nodiscard]] Eigen::Map<Eigen::MatrixXd> V(double* flat) const {  // hidden x inputs
    return {flat + v, hidden, inputs};
  }
  [[nodiscard]] Eigen::Map<Eigen::VectorXd> Vb(double* flat) const { return {flat + vb, hidden}; }
  [[nodiscard]] Eigen::Map<Eigen::MatrixXd> W(double* flat) const {  // outputs x hidden
    return {flat + w, outputs, hidden};
  }
  [[nodiscard]] Eigen::Map<Eigen::VectorXd> Wb(double* flat) const { return {flat + wb, outputs}; }
  [[nodiscard]] Eigen::Map<Eigen::MatrixXd> D(double* flat) const {  // outputs x inputs, or 0 x 0
    return {flat + d, d == size ? 0 : outputs, d == size ? 0 : inputs};
  }
  [[nodiscard]] Eigen::Map<const Eigen::MatrixXd> V(const double* flat) const {
    return {flat + v, hidden, inputs};
  }
  [[nodiscard]] Eigen::Map<const Eigen::VectorXd> Vb(const double* flat) const {
    return {flat + vb, hidden};
  }
  [[nodiscard]] Eigen::Map<const Eigen::MatrixXd> W(const double* flat) const {
    return {flat + w, outputs, hidden};
  }
  [[nodiscard]] Eigen::Map<const Eigen::VectorXd> Wb(const double* flat) const {
    return {flat + wb, outputs};
  }
  [[nodiscard]] Eigen::Map<const Eigen::MatrixXd> D(const double* flat) const {
    return {flat + d, d == size ? 0 : outputs, d == size ? 0 : inputs};
  }
};

class Mlp {
 public:
  /// Glorot-uniform weights drawn from `seed`, biases and D zero. Throws std::invalid_argument
  /// on a bad topology.
  explicit Mlp(const MlpTopology& topology = {}, std::uint64_t seed = 1);

  [[nodiscard]] const MlpTopology& topology() const { return topology_; }
  [[nodiscard]] const MlpLayout& layout() const { return layout_; }
  [[nodiscard]] Eigen::Index inputs() const { return topology_.inputs; }
  [[nodiscard]] Eigen::Index hidden() const { return topology_.hidden; }
  [[nodiscard]] Eigen::Index outputs() const { return topology_.outputs; }
  [[nodiscard]] Eigen::Index parameter_count() const { return layout_.size; }

  [[nodiscard]] const Eigen::VectorXd& parameters() const { return parameters_; }
  [[nodiscard]] Eigen::Map<Eigen::VectorXd> mutable_parameters() noexcept {
    return {parameters_.data(), parameters_.size()};
  }
  /// Throws std::invalid_argument unless `parameters` has parameter_count() entries.
  void set_parameters(const Eigen::Ref<const Eigen::VectorXd>& parameters);

  [[nodiscard]] Eigen::Map<const Eigen::MatrixXd> V() const { return layout_.V(data()); }
  [[nodiscard]] Eigen::Map<const Eigen::VectorXd> Vb() const { return layout_.Vb(data()); }
  [[nodiscard]] Eigen::Map<const Eigen::MatrixXd> W() const { return layout_.W(data()); }
  [[nodiscard]] Eigen::Map<const Eigen::VectorXd> Wb() const { return layout_.Wb(data()); }
  [[nodiscard]] Eigen::Map<const Eigen::MatrixXd> D() const { return layout_.D(data()); }
  [[nodiscard]] Eigen::Map<Eigen::MatrixXd> V() { return layout_.V(parameters_.data()); }
  [[nodiscard]] Eigen::Map<Eigen::VectorXd> Vb() { return layout_.Vb(parameters_.data()); }
  [[nodiscard]] Eigen::Map<Eigen::MatrixXd> W() { return layout_.W(parameters_.data()); }
  [[nodiscard]] Eigen::Map<Eigen::VectorXd> Wb() { return layout_.Wb(parameters_.data()); }
  [[nodiscard]] Eigen::Map<Eigen::MatrixXd> D() { return layout_.D(parameters_.data()); }

  /// The hidden outputs [hidden] and the outputs [outputs] for `input` [inputs]. The outputs must
  /// not alias the input.
  void forward(const Eigen::Ref<const Eigen::VectorXd>& input, Eigen::Ref<Eigen::VectorXd> hidden,
               Eigen::Ref<Eigen::VectorXd> output) const noexcept;

  /// dOutput/dInput = W diag(f'(net)) V + D at the pass whose hidden outputs are `hidden`,
  /// written into `jacobian` [outputs x inputs].
  void d_output_d_input(const Eigen::Ref<const Eigen::VectorXd>& hidden,
                        Eigen::Ref<Eigen::MatrixXd> jacobian) const noexcept;

  /// Vector-Jacobian product of the pass (`input`, `hidden`) for the loss gradient
  /// dL/dOutput [outputs]: ADDS dL/dparameters into `d_loss_d_parameters` [parameter_count()]
  /// and writes dL/dInput into `d_loss_d_input` [inputs]. This is how the controller is trained
  /// through the identifier's Jacobian (eqs. 28-33).
  void backward(const Eigen::Ref<const Eigen::VectorXd>& input,
                const Eigen::Ref<const Eigen::VectorXd>& hidden,
                const Eigen::Ref<const Eigen::VectorXd>& d_loss_d_output,
                Eigen::Ref<Eigen::VectorXd> d_loss_d_input,
                Eigen::Ref<Eigen::VectorXd> d_loss_d_parameters) const noexcept;

 private:
  [[nodiscard]] const double* data() const { return parameters_.data(); }

  MlpTopology topology_;
  MlpLayout layout_;
  Eigen::VectorXd parameters_;  // [layout_.size]
};

}  // namespace anpc::nn
