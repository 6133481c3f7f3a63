#pragma once
// The modified Elman network of the posture identifier (section III.A, eqs. 10-12, 65-68):
//
//   net_j = sum_i VH_ji G_i + sum_c VC_jc ctx_c + Vb_j        (65)
//   h_j   = f(net_j) = 2 / (1 + e^(-net_j)) - 1               (67)
//   O_k   = sum_j W_kj h_j + Wb_k  [+ sum_i D_ki G_i]         (11)
//   ctx(k+1) = alpha .* ctx(k) + beta .* h(k)                 (12)
//
// D is an optional direct linear connection from the inputs to the outputs (off by default, the
// paper's form): a structured model may need a linear part that the tanh units need not learn.
// The context has one unit per hidden unit, each with its own alpha_c, beta_c in (0, 1) (eq. 12
// allows one pair for the layer or one per unit; per unit is the general case).
//
// All trainable weights live in one flat vector (`parameters()`), so that an optimiser works on
// a vector; VH(), VC(), Vb(), W(), Wb(), D() are views into it. alpha and beta are fixed, as in
// the paper, and are not part of the parameters.
//
// The network is stateless in time: the recurrent state (`ElmanState`) belongs to the caller, who
// can copy it to predict ahead and restore it. Every method here is allocation-free once its
// arguments are allocated, provided vectors are passed as contiguous storage (a VectorXd, a column
// of a MatrixXd, a segment); an expression or a strided row makes Eigen copy it.

#include <Eigen/Core>
#include <cstdint>

namespace anpc::nn {

/// The sizes of the network; the defaults are the paper's 5-6-6-3.
struct ElmanTopology {
  Eigen::Index inputs = 5;           ///< G = [tau_R, tau_L, x, y, theta] in the paper (eq. 66)
  Eigen::Index hidden = 6;           ///< hidden units, and as many context units
  Eigen::Index outputs = 3;          ///< q_m(k+1) = (x_m, y_m, theta_m) in the paper
  bool direct_input_output = false;  ///< adds the linear connection D (outputs x inputs)
  /// Throws std::invalid_argument when a size is not positive.
  void validate() const;
  friend bool operator==(const ElmanTopology&, const ElmanTopology&) = default;
};

/// Where each block of weights sits in the flat parameter vector. Every block is a column-major
/// matrix; the order is VH, VC, Vb, W, Wb, then D when present. The same layout views a gradient.
struct ElmanLayout {
  explicit ElmanLayout(const ElmanTopology& topology);

  Eigen::Index inputs, hidden, outputs;
  Eigen::Index vh, vc, vb, w, wb, d;  ///< offsets of the blocks (d == size when D is absent)
  Eigen::Index size;                  ///< number of parameters

  // Views of the blocks of any flat vector of `size` entries (parameters or a gradient).
  [[nodiscard]] Eigen::Map<Eigen::MatrixXd> VH(double* flat) const {  // hidden x inputs
    return {flat + vh, hidden, inputs};
  }
  [[nodiscard]] Eigen::Map<Eigen::MatrixXd> VC(double* flat) const {  // hidden x hidden
    return {flat + vc, hidden, hidden};
  }
  [[nodiscard]] Eigen::Map<Eigen::VectorXd> Vb(double* flat) const { return {flat + vb, hidden}; }
  [[nodiscard]] Eigen::Map<Eigen::MatrixXd> W(double* flat) const {  // outputs x hidden
    return {flat + w, outputs, hidden};
  }
  [[nodiscard]] Eigen::Map<Eigen::VectorXd> Wb(double* flat) const { return {flat + wb, outputs}; }
  [[nodiscard]] Eigen::Map<Eigen::MatrixXd> D(double* flat) const {  // outputs x inputs, or 0 x 0
    return {flat + d, d == size ? 0 : outputs, d == size ? 0 : inputs};
  }
  [[nodiscard]] Eigen::Map<const Eigen::MatrixXd> VH(const double* flat) const {
    return {flat + vh, hidden, inputs};
  }
  [[nodiscard]] Eigen::Map<const Eigen::MatrixXd> VC(const double* flat) const {
    return {flat + vc, hidden, hidden};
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

/// The recurrent state between steps. Copy it to save, assign it back to restore (same sizes:
/// no allocation).
struct ElmanState {
  Eigen::VectorXd context;  ///< ctx(k), the context units the next step reads [hidden]
  Eigen::VectorXd hidden;   ///< h(k-1), the hidden outputs of the last step [hidden]
  /// Zero context and hidden outputs (the state before the first step).
  void reset() {
    context.setZero();
    hidden.setZero();
  }
};

/// Derivatives of one step, all evaluated at the step's hidden outputs h(k).
struct ElmanStepJacobians {
  Eigen::MatrixXd d_output_d_input;          ///< dO(k)/dG(k) = W F' VH + D       [outputs x inputs]
  Eigen::MatrixXd d_output_d_context;        ///< dO(k)/dctx(k) = W F' VC         [outputs x hidden]
  Eigen::MatrixXd d_next_context_d_input;    ///< dctx(k+1)/dG(k) = B F' VH       [hidden x inputs]
  Eigen::MatrixXd d_next_context_d_context;  ///< dctx(k+1)/dctx(k) = A + B F' VC [hidden x hidden]
  // (F' = diag(f'(net)), A = diag(alpha), B = diag(beta))
};

class ElmanNetwork {
 public:
  /// Weights (Glorot-uniform, biases and D zero) and alpha, beta (uniform in (0, 1)) drawn from
  /// `seed`. Throws std::invalid_argument on a bad topology.
  explicit ElmanNetwork(const ElmanTopology& topology = {}, std::uint64_t seed = 1);
  /// Weights drawn from `seed`; the given context gains (size hidden, each in (0, 1)).
  ElmanNetwork(const ElmanTopology& topology, const Eigen::VectorXd& alpha,
               const Eigen::VectorXd& beta, std::uint64_t seed = 1);

  [[nodiscard]] const ElmanTopology& topology() const { return topology_; }
  [[nodiscard]] const ElmanLayout& layout() const { return layout_; }
  [[nodiscard]] Eigen::Index inputs() const { return topology_.inputs; }
  [[nodiscard]] Eigen::Index hidden() const { return topology_.hidden; }
  [[nodiscard]] Eigen::Index outputs() const { return topology_.outputs; }
  [[nodiscard]] Eigen::Index parameter_count() const { return layout_.size; }

  // ---- Parameters ------------------------------------------------------------------------------
  [[nodiscard]] const Eigen::VectorXd& parameters() const { return parameters_; }
  /// Writable view of the flat parameters (fixed size). Allocation-free.
  [[nodiscard]] Eigen::Map<Eigen::VectorXd> mutable_parameters() noexcept {
    return {parameters_.data(), parameters_.size()};
  }
  /// Throws std::invalid_argument unless `parameters` has parameter_count() entries.
  void set_parameters(const Eigen::Ref<const Eigen::VectorXd>& parameters);

  [[nodiscard]] Eigen::Map<const Eigen::MatrixXd> VH() const { return layout_.VH(data()); }
  [[nodiscard]] Eigen::Map<const Eigen::MatrixXd> VC() const { return layout_.VC(data()); }
  [[nodiscard]] Eigen::Map<const Eigen::VectorXd> Vb() const { return layout_.Vb(data()); }
  [[nodiscard]] Eigen::Map<const Eigen::MatrixXd> W() const { return layout_.W(data()); }
  [[nodiscard]] Eigen::Map<const Eigen::VectorXd> Wb() const { return layout_.Wb(data()); }
  [[nodiscard]] Eigen::Map<const Eigen::MatrixXd> D() const { return layout_.D(data()); }
  [[nodiscard]] Eigen::Map<Eigen::MatrixXd> VH() { return layout_.VH(parameters_.data()); }
  [[nodiscard]] Eigen::Map<Eigen::MatrixXd> VC() { return layout_.VC(parameters_.data()); }
  [[nodiscard]] Eigen::Map<Eigen::VectorXd> Vb() { return layout_.Vb(parameters_.data()); }
  [[nodiscard]] Eigen::Map<Eigen::MatrixXd> W() { return layout_.W(parameters_.data()); }
  [[nodiscard]] Eigen::Map<Eigen::VectorXd> Wb() { return layout_.Wb(parameters_.data()); }
  [[nodiscard]] Eigen::Map<Eigen::MatrixXd> D() { return layout_.D(parameters_.data()); }

  /// Context gains of eq. 12 [hidden each].
  [[nodiscard]] const Eigen::VectorXd& alpha() const { return alpha_; }
  [[nodiscard]] const Eigen::VectorXd& beta() const { return beta_; }
  /// Throws std::invalid_argument unless both have `hidden` entries, each in (0, 1).
  void set_context_gains(const Eigen::VectorXd& alpha, const Eigen::VectorXd& beta);

  // ---- Forward ---------------------------------------------------------------------------------
  /// A zero state of the right sizes (allocates; do it at set-up).
  [[nodiscard]] ElmanState make_state() const;

  /// One step, eqs. 65, 67, 11: the hidden outputs h(k) and the outputs O(k) from the inputs G(k)
  /// [inputs] and the context ctx(k) [hidden]. The outputs must not alias the arguments.
  void forward_step(const Eigen::Ref<const Eigen::VectorXd>& input,
                    const Eigen::Ref<const Eigen::VectorXd>& context,
                    Eigen::Ref<Eigen::VectorXd> hidden,
                    Eigen::Ref<Eigen::VectorXd> output) const noexcept;

  /// Eq. 12: ctx(k+1) = alpha .* ctx(k) + beta .* h(k). `next_context` may be `context`.
  void update_context(const Eigen::Ref<const Eigen::VectorXd>& context,
                      const Eigen::Ref<const Eigen::VectorXd>& hidden,
                      Eigen::Ref<Eigen::VectorXd> next_context) const noexcept;

  /// forward_step then update_context on `state`: afterwards state.hidden is h(k) (the point at
  /// which to take this step's Jacobians) and state.context is ctx(k+1).
  void step(ElmanState& state, const Eigen::Ref<const Eigen::VectorXd>& input,
            Eigen::Ref<Eigen::VectorXd> output) const noexcept;

  // ---- Derivatives of a step (all at the step's hidden outputs h(k)) ---------------------------
  /// dO(k)/dG(k) = W diag(f'(net)) VH + D, written into `jacobian` [outputs x inputs] (eqs. 69-74
  /// are its torque columns).
  void d_output_d_input(const Eigen::Ref<const Eigen::VectorXd>& hidden,
                        Eigen::Ref<Eigen::MatrixXd> jacobian) const noexcept;

  /// Matrices of the right sizes for step_jacobians (allocates; do it at set-up).
  [[nodiscard]] ElmanStepJacobians make_step_jacobians() const;
  /// The four Jacobians of a step, w.r.t. its inputs G(k) and its context ctx(k), for chaining
  /// through a predicted horizon.
  void step_jacobians(const Eigen::Ref<const Eigen::VectorXd>& hidden,
                      ElmanStepJacobians& jacobians) const noexcept;

  /// Vector-Jacobian product of one step (eqs. 14-22, extended through the context): given the
  /// step's input G(k), context ctx(k), hidden outputs h(k) and the loss gradients dL/dO(k)
  /// [outputs] and dL/dctx(k+1) [hidden], writes dL/dG(k) [inputs] and dL/dctx(k) [hidden].
  /// Outputs must not alias arguments.
  void backward_step(const Eigen::Ref<const Eigen::VectorXd>& input,
                     const Eigen::Ref<const Eigen::VectorXd>& context,
                     const Eigen::Ref<const Eigen::VectorXd>& hidden,
                     const Eigen::Ref<const Eigen::VectorXd>& d_loss_d_output,
                     const Eigen::Ref<const Eigen::VectorXd>& d_loss_d_next_context,
                     Eigen::Ref<Eigen::VectorXd> d_loss_d_input,
                     Eigen::Ref<Eigen::VectorXd> d_loss_d_context) const noexcept;
  /// As above, and also ADDS this step's dL/dparameters into `d_loss_d_parameters`
  /// [parameter_count()], laid out as parameters().
  void backward_step(const Eigen::Ref<const Eigen::VectorXd>& input,
                     const Eigen::Ref<const Eigen::VectorXd>& context,
                     const Eigen::Ref<const Eigen::VectorXd>& hidden,
                     const Eigen::Ref<const Eigen::VectorXd>& d_loss_d_output,
                     const Eigen::Ref<const Eigen::VectorXd>& d_loss_d_next_context,
                     Eigen::Ref<Eigen::VectorXd> d_loss_d_input,
                     Eigen::Ref<Eigen::VectorXd> d_loss_d_context,
                     Eigen::Ref<Eigen::VectorXd> d_loss_d_parameters) const noexcept;

 private:
  [[nodiscard]] const double* data() const { return parameters_.data(); }
  void backward_step_impl(const Eigen::Ref<const Eigen::VectorXd>& input,
                          const Eigen::Ref<const Eigen::VectorXd>& context,
                          const Eigen::Ref<const Eigen::VectorXd>& hidden,
                          const Eigen::Ref<const Eigen::VectorXd>& d_loss_d_output,
                          const Eigen::Ref<const Eigen::VectorXd>& d_loss_d_next_context,
                          Eigen::Ref<Eigen::VectorXd> d_loss_d_input,
                          Eigen::Ref<Eigen::VectorXd> d_loss_d_context,
                          double* d_loss_d_parameters) const noexcept;

  ElmanTopology topology_;
  ElmanLayout layout_;
  Eigen::VectorXd parameters_;  // [layout_.size]
  Eigen::VectorXd alpha_;       // [hidden]
  Eigen::VectorXd beta_;        // [hidden]
};

}  // namespace anpc::nn
