// Media for the in-process allocation runner: what happens to a broadcast between its send step
// and its delivery. The TDMA medium of the emulation joins these in the next issue.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace tacc::channel {

struct Delivery {
  int receiver = 0;
  int sender = 0;
  int sent_step = 0;
  std::vector<uint8_t> bytes;
};

// A broadcast medium among num_agents agents. Not thread-safe.
class Medium {
 public:
  virtual ~Medium() = default;
  virtual std::string name() const = 0;
  // Broadcast by `sender` at `step` to every other agent.
  virtual void send(int step, int sender, const std::vector<uint8_t>& bytes) = 0;
  // Every delivery due at `step`, in the order the receivers get them. Call with increasing steps.
  virtual std::vector<Delivery> deliver(int step) = 0;
  // Nothing in flight.
  virtual bool idle() const = 0;
  // Largest delay in steps between send and delivery.
  virtual int max_delay_steps() const = 0;
};

// Every message reaches every other agent at the next step, in sender order.
class IdealMedium : public Medium {
 public:
  explicit IdealMedium(int num_agents) : num_agents_(num_agents) {}
  std::string name() const override { return "ideal"; }
  void send(int step, int sender, const std::vector<uint8_t>& bytes) override;
  std::vector<Delivery> deliver(int step) override;
  bool idle() const override { return queue_.empty(); }
  int max_delay_steps() const override { return 1; }

 private:
  int num_agents_;
  std::vector<Delivery> queue_;  // sent at the previous step
};

struct LossyMediumOptions {
  double loss_probability = 0.2;  // per (message, receiver), independent
  int max_delay_steps = 3;        // delay drawn uniformly from [1, max_delay_steps]
  uint64_t seed = 1;
};

// Seeded loss, random delay and reordering: each (message, receiver) pair is dropped with the
// loss probability, otherwise delivered after a uniform delay, and the deliveries due at a step
// are shuffled. Draws come from streams keyed by (seed, send step, sender, receiver), so they do
// not depend on call order.
class LossyMedium : public Medium {
 public:
  LossyMedium(int num_agents, const LossyMediumOptions& options);
  std::string name() const override;
  void send(int step, int sender, const std::vector<uint8_t>& bytes) override;
  std::vector<Delivery> deliver(int step) override;
  bool idle() const override { return in_flight_.empty(); }
  int max_delay_steps() const override { return options_.max_delay_steps; }

 private:
  int num_agents_;
  LossyMediumOptions options_;
  std::map<int, std::vector<Delivery>> in_flight_;  // by delivery step
};

}  // namespace tacc::channel
