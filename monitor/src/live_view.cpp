#include "flockmap/monitor/live_view.hpp"

#include <netdb.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cerrno>
#include <condition_variable>
#include <cstdint>
#include <cstring>
#include <mutex>
#include <thread>

#include <fmt/format.h>
#include <httplib.h>
#include <spdlog/spdlog.h>

#include "flockmap/monitor/live_snapshot.hpp"
#include "live_page.hpp"

namespace flockmap::monitor {

namespace {

using Clock = std::chrono::steady_clock;

// An event stream with nothing new sends a comment this often, so a client that went away is
// noticed (the write fails) and proxies keep the connection open.
constexpr std::chrono::seconds kHeartbeat{2};
constexpr std::size_t kMaxPayload = 4096;  // nothing here takes a body
constexpr std::size_t kMaxHeaders = 100;   // a browser sends about 15
constexpr int kSpareThreads = 4;           // beyond the event streams: page, snapshot, keep-alive

bool known_path(const std::string& path) {
  return path == "/" || path == "/events" || path == "/snapshot";
}

const char* reason_phrase(int status) {
  switch (status) {
    case 400:
      return "Bad Request";
    case 404:
      return "Not Found";
    case 405:
      return "Method Not Allowed";
    case 408:
      return "Request Timeout";
    case 413:
      return "Payload Too Large";
    case 414:
      return "URI Too Long";
    case 431:
      return "Request Header Fields Too Large";
    case 500:
      return "Internal Server Error";
    case 503:
      return "Service Unavailable";
    default:
      return "Error";
  }
}

void plain_error(httplib::Response& res, const std::string& detail = {}) {
  std::string body = fmt::format("{} {}\n", res.status, reason_phrase(res.status));
  if (!detail.empty()) body += detail + "\n";
  res.set_content(body, "text/plain; charset=utf-8");
}

std::string shown(const HttpEndpoint& at) {
  const bool v6 = at.host.find(':') != std::string::npos;
  return fmt::format(v6 ? "[{}]:{}" : "{}:{}", at.host, at.port);
}

// Why binding `at` fails, found by trying it with a plain socket (cpp-httplib only says that
// it did).
std::string bind_failure(const HttpEndpoint& at) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE;
  addrinfo* found = nullptr;
  const std::string port = std::to_string(at.port);
  const int rc = getaddrinfo(at.host.c_str(), port.c_str(), &hints, &found);
  if (rc != 0) return fmt::format("unknown address '{}' ({})", at.host, gai_strerror(rc));
  int err = 0;
  const int sock = socket(found->ai_family, found->ai_socktype, found->ai_protocol);
  if (sock < 0) {
    err = errno;
  } else {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    if (bind(sock, found->ai_addr, found->ai_addrlen) != 0 || listen(sock, 1) != 0) err = errno;
    close(sock);
  }
  freeaddrinfo(found);
  switch (err) {
    case EADDRINUSE:
      return "the port is in use (another monitor or program listens there)";
    case EADDRNOTAVAIL:
      return "not an address of this computer";
    case EACCES:
      return "permission denied (ports below 1024 need privileges)";
    case 0:
      return "cannot listen there";
    default:
      return std::strerror(err);
  }
}

}  // namespace

HttpEndpoint parse_http_endpoint(const std::string& text) {
  const std::string expected = "expected ADDR:PORT, for instance 127.0.0.1:8080";
  HttpEndpoint at;
  std::string port;
  if (!text.empty() && text.front() == '[') {
    const auto close = text.find(']');
    if (close == std::string::npos || close + 1 >= text.size() || text[close + 1] != ':') {
      throw std::invalid_argument("'" + text + "': " + expected + " or [::1]:8080");
    }
    at.host = text.substr(1, close - 1);
    port = text.substr(close + 2);
  } else {
    const auto colon = text.rfind(':');
    if (colon == std::string::npos) throw std::invalid_argument("'" + text + "': " + expected);
    at.host = text.substr(0, colon);
    port = text.substr(colon + 1);
    if (at.host.find(':') != std::string::npos) {
      throw std::invalid_argument("'" + text + "': write an IPv6 address in brackets, [::1]:8080");
    }
  }
  if (at.host.empty()) throw std::invalid_argument("'" + text + "': no address; " + expected);
  for (char c : at.host) {
    const bool ok = std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '.' || c == '-' ||
                    c == ':' || c == '_' || c == '%';
    if (!ok) throw std::invalid_argument("'" + text + "': '" + at.host + "' is not an address");
  }
  if (port.empty() || port.size() > 5 ||
      port.find_first_not_of("0123456789") != std::string::npos) {
    throw std::invalid_argument("'" + text + "': the port must be a number from 1 to 65535");
  }
  at.port = std::stoi(port);
  if (at.port < 1 || at.port > 65535) {
    throw std::invalid_argument("'" + text + "': the port must be a number from 1 to 65535");
  }
  return at;
}

struct LiveView::Impl {
  Impl(const MonitorNode& node, const scenario::Scenario& s, const protocol::Schedule& schedule,
       Options o)
      : model(node, s, schedule), options(o), start(Clock::now()), last_build(start) {}

  void publish(Clock::time_point now) {
    const double seconds = std::chrono::duration<double>(now - start).count();
    auto text = std::make_shared<const std::string>(model.to_json(seconds).dump(
        -1, ' ', false, nlohmann::ordered_json::error_handler_t::replace));
    {
      std::lock_guard<std::mutex> lock(mutex);
      latest = std::move(text);
      ++sequence;
    }
    changed.notify_all();
  }

  std::shared_ptr<const std::string> current() const {
    std::lock_guard<std::mutex> lock(mutex);
    return latest;
  }

  void routes();

  // The monitor's thread only.
  LiveSnapshot model;
  Options options;
  Clock::time_point start, last_build;

  // Shared with the server's threads.
  mutable std::mutex mutex;
  std::condition_variable changed;
  std::shared_ptr<const std::string> latest;  // guarded by mutex
  std::uint64_t sequence = 0;                 // guarded by mutex; counts snapshots
  bool stopping = false;                      // guarded by mutex
  std::atomic<int> streams{0};

  // Last, so that they go first.
  httplib::Server server;
  std::atomic<bool> serving_done{false};
  std::thread thread;
};

void LiveView::Impl::routes() {
  server.set_default_headers(
      {{"Cache-Control", "no-store"}, {"X-Content-Type-Options", "nosniff"}});
  server.set_payload_max_length(kMaxPayload);
  server.set_read_timeout(2);
  server.set_write_timeout(2);
  server.set_keep_alive_timeout(1);  // an idle connection delays the stop by at most this
  // cpp-httplib's default also sets SO_REUSEPORT, which would let a second server bind the
  // same port unnoticed: only SO_REUSEADDR (rebinding at once after a previous run).
  server.set_socket_options([](socket_t sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  const auto threads = static_cast<std::size_t>(options.max_streams + kSpareThreads);
  // cpp-httplib takes ownership of the queue it gets here.
  server.new_task_queue = [threads] { return new httplib::ThreadPool(threads); };

  server.set_pre_routing_handler([](const httplib::Request& req, httplib::Response& res) {
    const bool get = req.method == "GET" || req.method == "HEAD";
    const auto length = req.get_header_value<std::uint64_t>("Content-Length");
    const bool too_many = req.headers.size() > kMaxHeaders;
    if (get && length <= kMaxPayload && !too_many)
      return httplib::Server::HandlerResponse::Unhandled;
    res.status = !get ? (known_path(req.path) ? 405 : 404) : too_many ? 431 : 413;
    if (res.status == 405) res.set_header("Allow", "GET, HEAD");
    res.set_header("Connection", "close");  // its body, if any, stays unread
    plain_error(res);
    return httplib::Server::HandlerResponse::Handled;
  });
  server.set_error_handler([](const httplib::Request&, httplib::Response& res) {
    if (res.body.empty()) plain_error(res);
  });
  server.set_exception_handler(
      [](const httplib::Request& req, httplib::Response& res, std::exception_ptr ep) {
        std::string what = "unknown exception";
        try {
          if (ep) std::rethrow_exception(ep);
        } catch (const std::exception& e) {
          what = e.what();
        } catch (...) {
        }
        spdlog::warn("live view: {} {}: {}", req.method, req.path, what);
        res.status = 500;
        plain_error(res);
      });

  server.Get("/", [](const httplib::Request&, httplib::Response& res) {
    // Everything the page needs is in it; forbid loading anything from elsewhere.
    res.set_header("Content-Security-Policy",
                   "default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; "
                   "img-src data:; connect-src 'self'; base-uri 'none'; form-action 'none'");
    res.set_content(std::string(live_page()), "text/html; charset=utf-8");
  });
  server.Get("/snapshot", [this](const httplib::Request&, httplib::Response& res) {
    res.set_content(*current(), "application/json");
  });
  server.Get("/events", [this](const httplib::Request&, httplib::Response& res) {
    if (streams.fetch_add(1) >= options.max_streams) {
      streams.fetch_sub(1);
      res.status = 503;
      res.set_header("Retry-After", "5");
      plain_error(res, "too many live views are open");
      return;
    }
    res.set_chunked_content_provider(
        "text/event-stream",
        [this, sent = std::uint64_t{0}, first = true](std::size_t,
                                                      httplib::DataSink& sink) mutable {
          std::shared_ptr<const std::string> text;
          {
            std::unique_lock<std::mutex> lock(mutex);
            if (!first) {
              changed.wait_for(lock, kHeartbeat, [&] { return stopping || sequence != sent; });
            }
            if (stopping) {
              lock.unlock();
              sink.done();
              return true;
            }
            if (first || sequence != sent) {
              text = latest;
              sent = sequence;
            }
          }
          std::string chunk;
          if (first) chunk = "retry: 2000\n";  // reconnect after 2 s if the stream breaks
          first = false;
          chunk += text ? "data: " + *text + "\n\n" : std::string(": keep-alive\n\n");
          return sink.write(chunk.data(), chunk.size());
        },
        [this](bool /*success*/) { streams.fetch_sub(1); });
  });
}

LiveView::LiveView(const MonitorNode& node, const scenario::Scenario& s,
                   const protocol::Schedule& schedule, const HttpEndpoint& at)
    : LiveView(node, s, schedule, at, Options{}) {}

LiveView::LiveView(const MonitorNode& node, const scenario::Scenario& s,
                   const protocol::Schedule& schedule, const HttpEndpoint& at, Options options)
    : impl_(std::make_unique<Impl>(node, s, schedule, options)) {
  Impl& m = *impl_;
  m.publish(m.start);
  m.routes();
  if (!m.server.bind_to_port(at.host, at.port)) {
    throw ListenError(fmt::format("cannot listen on {}: {}", shown(at), bind_failure(at)));
  }
  m.thread = std::thread([&m] {
    m.server.listen_after_bind();
    m.serving_done = true;
  });
  // stop() only stops a server that runs: wait until it does.
  while (!m.server.is_running() && !m.serving_done)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  if (m.serving_done) {
    m.thread.join();
    throw ListenError(fmt::format("cannot listen on {}", shown(at)));
  }
  spdlog::info("live view at http://{}/", shown(at));
}

LiveView::~LiveView() {
  Impl& m = *impl_;
  {
    std::lock_guard<std::mutex> lock(m.mutex);
    m.stopping = true;
  }
  m.changed.notify_all();
  m.server.stop();
  if (m.thread.joinable()) m.thread.join();
}

void LiveView::on_step(const std::vector<protocol::Pose>& poses,
                       const protocol::LeaderState& leader, const SeriesRow& row) {
  Impl& m = *impl_;
  m.model.update(poses, leader, row);
  const auto now = Clock::now();
  if (!m.model.finished() && now - m.last_build < m.options.interval) return;
  m.last_build = now;
  m.publish(now);
}

std::string LiveView::snapshot() const { return *impl_->current(); }

}  // namespace flockmap::monitor
