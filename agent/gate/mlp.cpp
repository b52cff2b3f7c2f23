#include "agent/gate/mlp.hpp"

#include <cmath>

#include "agent/common/random.hpp"

namespace tacc::agent {

int MlpShape::num_parameters() const {
  int n = 0, in = inputs;
  for (int l = 0; l < layers; ++l) {
    n += hidden * in + hidden;
    in = hidden;
  }
  return n + in + 1;
}

Mlp::Mlp(const MlpShape& shape)
    : shape_(shape), params_(Eigen::VectorXd::Zero(shape.num_parameters())) {
  int at = 0;
  for (int l = 0; l <= shape_.layers; ++l) {
    offset_.push_back(at);
    at += rows(l) * cols(l) + rows(l);
  }
}

int Mlp::rows(int l) const { return l < shape_.layers ? shape_.hidden : 1; }
int Mlp::cols(int l) const { return l == 0 ? shape_.inputs : shape_.hidden; }

Eigen::Map<const Eigen::MatrixXd> Mlp::weights(int l) const {
  return {params_.data() + offset_[l], rows(l), cols(l)};
}
Eigen::Map<const Eigen::VectorXd> Mlp::biases(int l) const {
  return {params_.data() + offset_[l] + rows(l) * cols(l), rows(l)};
}

void Mlp::initialize(uint64_t seed, double output_scale) {
  Rng rng(seed);
  params_.setZero();
  for (int l = 0; l <= shape_.layers; ++l) {
    const double limit =
        std::sqrt(6.0 / (rows(l) + cols(l))) * (l == shape_.layers ? output_scale : 1.0);
    double* w = params_.data() + offset_[l];
    for (int i = 0; i < rows(l) * cols(l); ++i) w[i] = rng.uniform(-limit, limit);
  }
}

double Mlp::forward(const Eigen::Ref<const Eigen::VectorXd>& x, Workspace& ws) const {
  const int L = shape_.layers;
  if (static_cast<int>(ws.activations.size()) != L + 1) {
    ws.activations.resize(L + 1);
    ws.activations[0].resize(shape_.inputs);
    for (int l = 1; l <= L; ++l) ws.activations[l].resize(shape_.hidden);
  }
  ws.activations[0] = x;
  for (int l = 0; l < L; ++l) {
    Eigen::VectorXd& out = ws.activations[l + 1];
    out.noalias() = weights(l) * ws.activations[l];
    out += biases(l);
    out = out.array().tanh();
  }
  return weights(L).row(0).dot(ws.activations[L]) + biases(L)(0);
}

void Mlp::backward(const Workspace& ws, double upstream, Eigen::Ref<Eigen::VectorXd> grad) const {
  const int L = shape_.layers;
  // Output layer.
  Eigen::Map<Eigen::MatrixXd> gw_out(grad.data() + offset_[L], 1, shape_.hidden);
  gw_out.row(0).noalias() += upstream * ws.activations[L].transpose();
  grad(offset_[L] + shape_.hidden) += upstream;
  Eigen::VectorXd delta = upstream * weights(L).row(0).transpose();  // d out / d a_L
  for (int l = L - 1; l >= 0; --l) {
    // Through tanh: d/dz = (1 - a^2).
    delta.array() *= 1.0 - ws.activations[l + 1].array().square();
    Eigen::Map<Eigen::MatrixXd> gw(grad.data() + offset_[l], rows(l), cols(l));
    gw.noalias() += delta * ws.activations[l].transpose();
    Eigen::Map<Eigen::VectorXd>(grad.data() + offset_[l] + rows(l) * cols(l), rows(l)) += delta;
    if (l > 0) delta = weights(l).transpose() * delta;
  }
}

Status Mlp::set_parameters(const Eigen::VectorXd& p) {
  if (p.size() != params_.size())
    return Error::invalid_argument("expected " + std::to_string(params_.size()) +
                                   " parameters, got " + std::to_string(p.size()));
  if (!p.allFinite()) return Error::invalid_argument("non-finite parameter");
  params_ = p;
  return {};
}

}  // namespace tacc::agent
