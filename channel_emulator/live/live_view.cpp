#include "channel_emulator/live/live_view.hpp"

#include <chrono>
#include <thread>

namespace tacc::channel {

Result<std::unique_ptr<LiveView>> LiveView::start(int port, LiveMode mode) {
  std::unique_ptr<LiveView> v(new LiveView(mode));
  auto server = LiveServer::start(port, v->feed_);
  if (!server) return server.error();
  v->server_ = std::move(*server);
  return v;
}

void LiveView::serve_until(const std::atomic<bool>& stop) {
  if (!feed_.done()) feed_.on_end();
  while (!stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  feed_.close();
  server_->stop();
}

}  // namespace tacc::channel
