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

/// The Host header values ("name:port", lower case, IPv6 in brackets) the live view bound to
/// `at` answers: the name it was bound to; for a loopback address (127.0.0.0/8, ::1,
/// localhost) also localhost, 127.0.0.1 and [::1]; for a wildcard (0.0.0.0, ::) also localhost
/// and this computer's host name (any address literal is taken too, see host_allowed); for
/// any other address also this computer's host name. A page of another name that resolves to
/// one of these addresses (DNS rebinding) is refused.
std::vector<std::string> allowed_hosts(const HttpEndpoint& at);
/// Whether a request with this Host header is answered (`allowed` from allowed_hosts; `at` the
/// endpoint). Bound to a wildcard, any IP address literal with the right port is answered too:
/// no DNS answer can make a page's origin an address literal.
bool host_allowed(const std::string& host_header, const HttpEndpoint& at,
                  const std::vector<std::string>& allowed);
/// Whether `at` is a loopback address (or a name all of whose addresses are).
bool is_loopback(const HttpEndpoint& at);

/// The token of --http-token-file FILE (its first line, without surrounding blanks), or else
/// of the environment variable FLOCKMAP_HTTP_TOKEN (unless empty); "" for none. Throws std::invalid_argument
/// if the file cannot be read or holds no token.
std::string read_http_token(const std::string& token_file);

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
/// method other than GET or HEAD, 413/414/431 for oversized requests, 400 for malformed ones,
/// 403 for a Host header it does not answer (allowed_hosts), 401 for a missing or wrong token
/// (Options::token; given as ?token=T or in an "Authorization: Bearer T" header).
class LiveView final : public StepSink {
 public:
  struct Options {
    std::chrono::milliseconds interval{100};  ///< shortest time between two snapshots
    int max_streams = 8;                      ///< concurrent /events clients (503 beyond)
    std::string token;  ///< if not empty, a request without it is refused (401)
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
