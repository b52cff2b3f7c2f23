// How the frame engine reaches the swarm's nodes. A host serves a set of node ids: the virtual
// host runs them in this process; the DDS host talks to tacc_agent processes. Per frame the
// engine calls send() on every host, then collect() on every host.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "agent/node/agent_node.hpp"
#include "agent/scenario/scenario.hpp"

namespace tacc::channel {

struct Downlink {
  int node = 0;
  int frame = 0;
  std::vector<agent::ReceivedMessage> deliveries;  // delivered during frame - 1, in slot order
  agent::ChannelFeedback feedback;                 // the node's medium access after frame - 1
};

struct CollectResult {
  // Indexed by node id (size: number of agents); only the host's own nodes are filled.
  std::vector<std::optional<agent::NodeFrameOutput>> uplinks;
  std::vector<int> late;  // realtime: answers for this frame that came after its deadline
  int invalid = 0;        // uplinks the host dropped (unknown node, wrong frame or episode, ...)
  // Of those, the uplinks of a node's own that validate_uplink refused: (node, reason). A host
  // that waits on after refusing one (a DDS host) lists it too, whether or not a valid one came.
  std::vector<std::pair<int, std::string>> rejected;
  // Indexed by node id: the engine moves the previous frame's uplinks here before collect(), so
  // that a host may fill this frame's into their memory (the virtual host does); others ignore it.
  std::vector<agent::NodeFrameOutput> spare;
};

// Checks an uplink before it may touch the environment: it answers `frame` for `node`, its
// bundle fits the agent's capacity and its path is a permutation of it with valid task ids, and
// a transmitted message decodes and names the node as its sender. A corruption error with the
// reason otherwise. The message's decoding is taken from `wire` if given (made of the same bytes
// as u.message), so that the check and the message's receivers share one; null: decoded here.
Status validate_uplink(const agent::Scenario& scenario, int node, int frame,
                       const agent::NodeFrameOutput& u,
                       const agent::WireMessage* wire = nullptr);

// How a host reached its nodes over a transport (the DDS host; zero for the others): frames,
// downlinks that asked for an answer (barrier round trips), downlinks that did not (deliveries
// to a busy node), frames in which it wrote no downlink at all.
struct FrameProtocolCounts {
  int64_t frames = 0;
  int64_t round_trips = 0;
  int64_t oneway_downlinks = 0;
  int64_t silent_frames = 0;
};

class NodeHost {
 public:
  virtual ~NodeHost() = default;
  virtual const std::vector<int>& nodes() const = 0;
  // `downlinks` is indexed by node id; the host sends its own nodes' entries.
  virtual void send(int frame, const std::vector<Downlink>& downlinks) = 0;
  // send() by an engine that lets the host take the deliveries' messages out of its nodes'
  // entries of `downlinks` until collect() returns (the engine refills them for the next frame).
  virtual void send_taking(int frame, std::vector<Downlink>& downlinks) { send(frame, downlinks); }
  virtual void collect(int frame, CollectResult& result) = 0;
  // The engine gave up on this node (missed the barrier); the host stops waiting for it.
  virtual void mark_down(int /*node*/) {}
  // Realtime clock: collect() must return by this time; answers after it are late.
  virtual void set_deadline(std::chrono::steady_clock::time_point /*deadline*/) {}
  // Before the first frame: the host's nodes that never joined the episode (a DDS node that did
  // not connect or was not ready in time). The engine marks them down at frame 1.
  virtual std::vector<int> absent() const { return {}; }
  virtual FrameProtocolCounts frame_protocol() const { return {}; }
};

// A NodeHost that forwards to one that lives longer (a DdsHost serving many episodes, each
// with a frame engine of its own; virtual nodes whose decisions are read after the episode).
class BorrowedHost : public NodeHost {
 public:
  explicit BorrowedHost(NodeHost& host) : host_(host) {}
  const std::vector<int>& nodes() const override { return host_.nodes(); }
  void send(int frame, const std::vector<Downlink>& d) override { host_.send(frame, d); }
  void send_taking(int frame, std::vector<Downlink>& d) override { host_.send_taking(frame, d); }
  void collect(int frame, CollectResult& r) override { host_.collect(frame, r); }
  void mark_down(int node) override { host_.mark_down(node); }
  void set_deadline(std::chrono::steady_clock::time_point t) override { host_.set_deadline(t); }
  std::vector<int> absent() const override { return host_.absent(); }
  FrameProtocolCounts frame_protocol() const override { return host_.frame_protocol(); }

 private:
  NodeHost& host_;
};

// Agents hosted inside the channel process: the paper's virtual nodes. With an external gate
// (GateKind::kExternal, the Python environment) send() runs the first half of every node's frame
// (AgentNode::begin_frame): deciding() lists the nodes whose gate must decide (indices into
// node(), ascending), and collect() finishes every node's frame with the actions given by
// set_action() in between (unset: hold back). Other gates run the whole frame in collect().
class VirtualHost : public NodeHost {
 public:
  VirtualHost(const agent::Scenario& scenario, const std::vector<int>& nodes, uint64_t episode_seed,
              const agent::GateOptions& gate = {});
  const agent::AgentNode& node(size_t i) const { return nodes_[i]; }
  const std::vector<int>& nodes() const override { return ids_; }
  void send(int frame, const std::vector<Downlink>& downlinks) override;
  void send_taking(int frame, std::vector<Downlink>& downlinks) override;
  void collect(int frame, CollectResult& result) override;
  const std::vector<int>& deciding() const { return deciding_; }
  void set_action(size_t i, bool transmit) { actions_[i] = transmit; }

 private:
  void start(int frame, const std::vector<Downlink>& downlinks);  // send()'s work, either way

  std::vector<int> ids_;
  std::vector<agent::AgentNode> nodes_;
  std::vector<const Downlink*> pending_;
  std::vector<Downlink>* taking_ = nullptr;  // send_taking()'s downlinks, until collect()
  bool external_ = false;
  std::vector<int> deciding_;
  std::vector<char> actions_;
};

}  // namespace tacc::channel
