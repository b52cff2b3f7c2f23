// The live view of one run, as tacc_channel --serve and tacc_replay --serve start it: a LiveFeed
// the run's frames go to (observer()) and the server of its page on 127.0.0.1 (live_server.hpp).
// Nothing the view does reaches the run: the frame loop appends to the feed and goes on.
#pragma once

#include <atomic>
#include <memory>
#include <string>

#include "agent/common/status.hpp"
#include "channel_emulator/live/live_feed.hpp"
#include "channel_emulator/live/live_server.hpp"

namespace tacc::channel {

class LiveView {
 public:
  // Serves on 127.0.0.1:port (0: a free port). Errors: invalid argument naming --serve (a port
  // in use or not permitted).
  static Result<std::unique_ptr<LiveView>> start(int port, LiveMode mode);

  // What the run tells its frames (EmulationOptions::observer, replay_record's observer).
  FrameObserver* observer() { return &feed_; }
  std::string url() const { return server_->url(); }
  // Once the run is over: keeps the page and every frame served, for stepping through them,
  // until `stop` becomes true (checked every 100 ms). Marks the feed done first, so an
  // interrupted run's page says so too.
  void serve_until(const std::atomic<bool>& stop);

 private:
  explicit LiveView(LiveMode mode) : feed_(mode) {}
  LiveFeed feed_;
  std::unique_ptr<LiveServer> server_;
};

}  // namespace tacc::channel
