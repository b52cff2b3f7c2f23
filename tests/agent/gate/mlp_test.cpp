#include "agent/gate/mlp.hpp"

#include <gtest/gtest.h>

#include "agent/common/random.hpp"

namespace tacc::agent {
namespace {

// Central differences with h = 1e-6 on a function of ~5k parameters whose second derivatives
// are O(1): truncation error ~h^2 and rounding ~1e-16/h, so agreement to 1e-6 relative (plus a
// 1e-8 absolute floor for near-zero gradients) is what a correct backward pass must reach.
TEST(Mlp, GradientsMatchFiniteDifferences) {
  for (const MlpShape shape : {MlpShape{8, 64, 2}, MlpShape{5, 7, 1}, MlpShape{3, 4, 3}}) {
    Mlp net(shape);
    net.initialize(3, 1.0);
    Rng rng(11);
    Eigen::VectorXd x(shape.inputs);
    for (int i = 0; i < shape.inputs; ++i) x(i) = rng.uniform(-2, 2);
    Mlp::Workspace ws;
    net.forward(x, ws);
    Eigen::VectorXd grad = Eigen::VectorXd::Zero(shape.num_parameters());
    net.backward(ws, 1.0, grad);
    const double h = 1e-6;
    for (int i = 0; i < shape.num_parameters(); i += std::max(1, shape.num_parameters() / 400)) {
      Mlp plus = net, minus = net;
      plus.mutable_parameters()(i) += h;
      minus.mutable_parameters()(i) -= h;
      Mlp::Workspace w1, w2;
      const double numeric = (plus.forward(x, w1) - minus.forward(x, w2)) / (2 * h);
      EXPECT_NEAR(grad(i), numeric, 1e-8 + 1e-6 * std::abs(numeric)) << "parameter " << i;
    }
  }
}

TEST(Mlp, BackwardAccumulatesAndScalesByTheUpstreamGradient) {
  Mlp net({4, 6, 2});
  net.initialize(5, 1.0);
  Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(4, -1, 1);
  Mlp::Workspace ws;
  net.forward(x, ws);
  Eigen::VectorXd once = Eigen::VectorXd::Zero(net.shape().num_parameters()), twice = once;
  net.backward(ws, 1.0, once);
  net.backward(ws, 0.5, twice);
  net.backward(ws, 1.5, twice);
  EXPECT_LT((twice - 2 * once).norm(), 1e-12);
}

TEST(Mlp, InitialisationIsSeededAndParametersAreChecked) {
  Mlp a({8, 64, 2}), b({8, 64, 2}), c({8, 64, 2});
  a.initialize(1);
  b.initialize(1);
  c.initialize(2);
  EXPECT_EQ(a.parameters(), b.parameters());
  EXPECT_NE(a.parameters(), c.parameters());
  EXPECT_EQ(a.shape().num_parameters(), 8 * 64 + 64 + 64 * 64 + 64 + 64 + 1);
  EXPECT_FALSE(a.set_parameters(Eigen::VectorXd::Zero(3)).ok());
  Eigen::VectorXd bad = a.parameters();
  bad(7) = std::nan("");
  EXPECT_FALSE(a.set_parameters(bad).ok());
  EXPECT_EQ(a.parameters(), b.parameters());  // refused: unchanged
}

}  // namespace
}  // namespace tacc::agent
