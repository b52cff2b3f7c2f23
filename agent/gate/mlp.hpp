// A small multilayer perceptron in Eigen: input -> [hidden, tanh] x L -> one linear output.
// The gate (actor: the output is the logit of P(transmit)), the central critic and the penalty
// network of MOCPO are all of this shape. Forward and backward passes work on preallocated
// buffers; parameters are one flat vector (for Adam, checkpoints and the Policy file).
// Thread-compatible: one Mlp per thread, or const forward() calls with a Workspace each.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "agent/common/status.hpp"

namespace tacc::agent {

struct MlpShape {
  int inputs = 8;
  int hidden = 64;
  int layers = 2;  // hidden layers
  int num_parameters() const;
  bool operator==(const MlpShape&) const = default;
};

class Mlp {
 public:
  // Per-call scratch: activations of every layer, kept for backward().
  struct Workspace {
    std::vector<Eigen::VectorXd> activations;  // [0] = input, [l] = tanh output of layer l
  };

  explicit Mlp(const MlpShape& shape);
  const MlpShape& shape() const { return shape_; }

  // Deterministic initialisation: scaled uniform (Glorot) weights from `seed`, zero biases, and
  // the output layer scaled by `output_scale` (small for policies, so they start near p = 0.5).
  void initialize(uint64_t seed, double output_scale = 0.01);

  // Output for input x (size shape().inputs). The workspace is resized on first use.
  double forward(const Eigen::Ref<const Eigen::VectorXd>& x, Workspace& ws) const;
  // Adds d(output)/d(parameters) * upstream to `grad` (size num_parameters()), using the
  // activations forward() left in `ws`.
  void backward(const Workspace& ws, double upstream, Eigen::Ref<Eigen::VectorXd> grad) const;

  const Eigen::VectorXd& parameters() const { return params_; }
  // Refuses a vector of the wrong size or with non-finite values.
  Status set_parameters(const Eigen::VectorXd& p);
  Eigen::VectorXd& mutable_parameters() { return params_; }

 private:
  // Views of layer l's weights (rows x cols) and biases inside params_.
  Eigen::Map<const Eigen::MatrixXd> weights(int l) const;
  Eigen::Map<const Eigen::VectorXd> biases(int l) const;
  int rows(int l) const;
  int cols(int l) const;

  MlpShape shape_;
  Eigen::VectorXd params_;
  std::vector<int> offset_;  // start of layer l's weights; biases follow them
};

}  // namespace tacc::agent
