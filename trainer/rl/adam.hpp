// Adam (Kingma and Ba 2015) over a flat parameter vector.
#pragma once

#include <Eigen/Dense>

namespace tacc::trainer {

struct AdamOptions {
  double learning_rate = 3e-4;
  double beta1 = 0.9;
  double beta2 = 0.999;
  double epsilon = 1e-8;
  double max_grad_norm = 0.5;  // gradients are clipped to this norm first (0: off)
};

class Adam {
 public:
  Adam(int size, const AdamOptions& o)
      : o_(o), m_(Eigen::VectorXd::Zero(size)), v_(Eigen::VectorXd::Zero(size)) {}
  // params -= step(grad): a descent step on the loss whose gradient is `grad`.
  void step(Eigen::Ref<Eigen::VectorXd> params, Eigen::VectorXd grad) {
    if (o_.max_grad_norm > 0) {
      const double n = grad.norm();
      if (n > o_.max_grad_norm) grad *= o_.max_grad_norm / n;
    }
    ++t_;
    m_ = o_.beta1 * m_ + (1 - o_.beta1) * grad;
    v_ = o_.beta2 * v_ + (1 - o_.beta2) * grad.cwiseProduct(grad);
    const double c1 = 1 - std::pow(o_.beta1, t_), c2 = 1 - std::pow(o_.beta2, t_);
    params.array() -=
        o_.learning_rate * (m_.array() / c1) / ((v_.array() / c2).sqrt() + o_.epsilon);
  }
  int steps() const { return t_; }
  // The moments and step count (a training checkpoint keeps them so that a resumed run takes the
  // steps the uninterrupted one would). restore() expects vectors of the optimiser's size.
  const Eigen::VectorXd& first_moment() const { return m_; }
  const Eigen::VectorXd& second_moment() const { return v_; }
  void restore(const Eigen::VectorXd& m, const Eigen::VectorXd& v, int steps) {
    m_ = m;
    v_ = v;
    t_ = steps;
  }

 private:
  AdamOptions o_;
  Eigen::VectorXd m_, v_;
  int t_ = 0;
};

}  // namespace tacc::trainer
