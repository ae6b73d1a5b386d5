#pragma once

#include <chrono>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "flockmap/monitor/monitor_runner.hpp"
#include "flockmap/protocol/schedule.hpp"
#include "flockmap/scenario/scenario.hpp"

namespace flockmap::monitor {

/// Where the live view listens.
struct HttpEndpoint {
  std::string host;  ///< an IPv4 address, an IPv6 address (without brackets) or a host name
  int port = 0;      ///< 1 to 65535
};

/// Parses "ADDR:PORT" ("127.0.0.1:8080", "[::1]:8080", "localhost:8080"). Throws
/// std::invalid_argument saying what is wrong.
HttpEndpoint parse_http_endpoint(const std::string& text);

/// The live view could not listen where it was asked to (address in use, not an address of
/// this computer, no permission).
class ListenError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The monitor's live view, a StepSink that serves over HTTP, on threads of its own:
///   GET /          the page (HTML, script and style embedded; nothing loaded from elsewhere)
///   GET /events    server-sent events (text/event-stream): the snapshot, whenever it changes
///   GET /snapshot  the latest snapshot (application/json), for scripts
/// The snapshot (LiveSnapshot) is rebuilt on the monitor's thread at most once per
/// `interval` of wall time (and at the last step); readers only copy a shared pointer to its
/// text under a mutex. Anything else gets a 4xx answer: 404 for an unknown path, 405 for a
/// method other than GET or HEAD, 413/414/431 for oversized requests, 400 for malformed ones.
class LiveView final : public StepSink {
 public:
  struct Options {
    std::chrono::milliseconds interval{100};  ///< shortest time between two snapshots
    int max_streams = 8;                      ///< concurrent /events clients (503 beyond)
  };

  /// Listens on `at` before returning; throws ListenError if it cannot.
  /// @pre node outlives the LiveView.
  LiveView(const MonitorNode& node, const scenario::Scenario& s, const protocol::Schedule& schedule,
           const HttpEndpoint& at, Options options);
  LiveView(const MonitorNode& node, const scenario::Scenario& s, const protocol::Schedule& schedule,
           const HttpEndpoint& at);
  /// Ends the event streams, stops the server and joins its threads.
  ~LiveView() override;
  LiveView(const LiveView&) = delete;
  LiveView& operator=(const LiveView&) = delete;

  void on_step(const std::vector<protocol::Pose>& poses, const protocol::LeaderState& leader,
               const SeriesRow& row) override;

  /// The latest snapshot, as served at /snapshot.
  std::string snapshot() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace flockmap::monitor
