#include "exo/hal/socketcand_bus.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstring>
#include <ctime>

#include "exo/hal/socketcan_bus.hpp"

namespace exo::hal {
namespace sc = socketcand;
namespace {
long long mono_ms() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<long long>(ts.tv_sec) * 1000 + ts.tv_nsec / 1'000'000;
}
std::int64_t mono_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}
bool send_all(int fd, std::string_view s, long long deadline_ms) {
  std::size_t off = 0;
  while (off < s.size()) {
    const ssize_t r = ::send(fd, s.data() + off, s.size() - off, MSG_NOSIGNAL);
    if (r > 0) {
      off += static_cast<std::size_t>(r);
      continue;
    }
    if (r < 0 && errno == EINTR) continue;
    if (r < 0 && (errno == EAGAIN || errno == EWOULDBLOCK) && mono_ms() < deadline_ms) {
      pollfd p{fd, POLLOUT, 0};
      (void)::poll(&p, 1, 10);
      continue;
    }
    return false;
  }
  return true;
}
}  // namespace

bool parse_endpoint(std::string_view text, SocketcandEndpoint& ep, std::string* err) {
  const auto colon = text.rfind(':');
  std::string_view host =
      colon == std::string_view::npos ? std::string_view{} : text.substr(0, colon);
  std::string_view port = colon == std::string_view::npos ? text : text.substr(colon + 1);
  unsigned v = 0;
  const auto r = std::from_chars(port.data(), port.data() + port.size(), v);
  if (port.empty() || r.ec != std::errc{} || r.ptr != port.data() + port.size() || v == 0 ||
      v > 65535) {
    if (err) *err = "bad port in endpoint '" + std::string(text) + "' (want host:port)";
    return false;
  }
  in_addr a{};
  const std::string h = host.empty() ? std::string("127.0.0.1") : std::string(host);
  if (inet_pton(AF_INET, h.c_str(), &a) != 1) {
    if (err) *err = "bad IPv4 address '" + h + "' in endpoint (numeric host expected)";
    return false;
  }
  ep.host = h;
  ep.port = static_cast<std::uint16_t>(v);
  return true;
}

SocketcandBus::~SocketcandBus() { close(); }

void SocketcandBus::close() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  tx_len_ = 0;
  rx_.clear();
}

bool SocketcandBus::wait_for(sc::Kind k, long long deadline_ms, const char* what) {
  for (;;) {
    std::string_view msg;
    while (rx_.next(msg)) {
      sc::Message m;
      if (!sc::parse(msg, m)) continue;
      if (m.kind == k) return true;
      if (m.kind == sc::Kind::kError) {
        err_ = "socketcand: '" + std::string(msg) + "' while waiting for " + what;
        return false;
      }
      // Frames before the handshake ends (a daemon already in raw mode) are not ours yet.
    }
    const long long left = deadline_ms - mono_ms();
    if (left <= 0) {
      err_ = std::string("socketcand: timeout waiting for ") + what;
      return false;
    }
    pollfd p{fd_, POLLIN, 0};
    const int pr = ::poll(&p, 1, static_cast<int>(left));
    if (pr < 0 && errno == EINTR) continue;
    if (pr <= 0) continue;
    const auto w = rx_.writable();
    const ssize_t r = ::recv(fd_, w.data, w.size, 0);
    if (r == 0) {
      err_ = std::string("socketcand: connection closed while waiting for ") + what;
      return false;
    }
    if (r < 0) {
      if (errno == EINTR || errno == EAGAIN) continue;
      err_ = std::string("socketcand: recv: ") + std::strerror(errno);
      return false;
    }
    rx_.commit(static_cast<std::size_t>(r));
  }
}

bool SocketcandBus::handshake(const SocketcandEndpoint& ep, long long deadline) {
  if (!wait_for(sc::Kind::kHi, deadline, "'< hi >'")) return false;
  if (!send_all(fd_, "< open " + ep.channel + " >", deadline) ||
      !wait_for(sc::Kind::kOk, deadline, "'< ok >' to open"))
    return false;
  if (!send_all(fd_, "< rawmode >", deadline) ||
      !wait_for(sc::Kind::kOk, deadline, "'< ok >' to rawmode"))
    return false;
  if (opt_.echo_sync &&
      (!send_all(fd_, "< echo >", deadline) || !wait_for(sc::Kind::kEcho, deadline, "echo")))
    return false;
  return true;
}

bool SocketcandBus::open(const SocketcandEndpoint& ep, const Options& opt) {
  close();
  opt_ = opt;
  err_.clear();
  level_ = events_ = 0;
  name_ = ep.channel + "@" + ep.host + ":" + std::to_string(ep.port);
  const long long deadline = mono_ms() + opt.timeout_ms;
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_port = htons(ep.port);
  if (inet_pton(AF_INET, ep.host.c_str(), &sa.sin_addr) != 1) {
    err_ = "socketcand: bad IPv4 address '" + ep.host + "'";
    return false;
  }
  // Retry connect until the deadline: the hub may still be starting (like python-can does).
  for (;;) {
    fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd_ < 0) {
      err_ = std::string("socketcand: socket: ") + std::strerror(errno);
      return false;
    }
    if (::connect(fd_, reinterpret_cast<const sockaddr*>(&sa), sizeof sa) == 0) break;
    const int e = errno;
    ::close(fd_);
    fd_ = -1;
    if (mono_ms() + 50 >= deadline) {
      err_ = "socketcand: connect " + ep.host + ":" + std::to_string(ep.port) + ": " +
             std::strerror(e);
      return false;
    }
    ::usleep(50'000);
  }
  const int one = 1;
  (void)::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  if (!handshake(ep, deadline)) {
    ::close(fd_);
    fd_ = -1;
    return false;
  }
  const int fl = ::fcntl(fd_, F_GETFL, 0);
  if (fl < 0 || ::fcntl(fd_, F_SETFL, fl | O_NONBLOCK) < 0) {
    err_ = std::string("socketcand: O_NONBLOCK: ") + std::strerror(errno);
    close();
    return false;
  }
  return true;
}

void SocketcandBus::lost() noexcept {
  level_ |= busstat::kDisconnected;
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  tx_len_ = 0;
}

bool SocketcandBus::flush() noexcept {
  if (fd_ < 0) return false;
  std::size_t off = 0;
  while (off < tx_len_) {
    const ssize_t r = ::send(fd_, tx_.data() + off, tx_len_ - off, MSG_DONTWAIT | MSG_NOSIGNAL);
    if (r > 0) {
      off += static_cast<std::size_t>(r);
      continue;
    }
    if (r < 0 && errno == EINTR) continue;
    if (r < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) break;
    lost();  // EPIPE, ECONNRESET, ...
    return false;
  }
  if (off > 0) {
    std::memmove(tx_.data(), tx_.data() + off, tx_len_ - off);
    tx_len_ -= off;
  }
  return true;
}

bool SocketcandBus::send(const CanFrame& f) noexcept {
  if (fd_ < 0 || !flush()) {
    ++counters_.tx_dropped;
    return false;
  }
  char line[64];
  const std::size_t n = sc::format_send(line, sizeof line, f);
  if (n == 0 || tx_len_ + n > tx_.size()) {
    ++counters_.tx_dropped;
    events_ |= busstat::kTxOverflow;
    return false;
  }
  std::memcpy(tx_.data() + tx_len_, line, n);
  tx_len_ += n;
  ++counters_.tx;
  (void)flush();
  return true;
}

// Returns true if msg produced a frame in *out.
bool SocketcandBus::handle(std::string_view msg, CanFrame* out) noexcept {
  sc::Message m;
  if (!sc::parse(msg, m)) {
    ++proto_errors_;
    return false;
  }
  switch (m.kind) {
    case sc::Kind::kFrame:
    case sc::Kind::kRtr:
      *out = m.frame;
      if (!opt_.remote_stamps) out->t_ns = mono_ns();
      return true;
    case sc::Kind::kError:
      if (m.error_numeric) {
        ++counters_.error_frames;
        const std::uint32_t b = SocketCanBus::error_bits(m.frame.id, nullptr, 0);
        // socketcand sends only the error class: bus-off is reported, its end is not.
        level_ |= b & busstat::kBusOff;
        events_ |= b & ~busstat::kBusOff;
      } else {
        ++proto_errors_;  // e.g. "< error unknown command >"
      }
      return false;
    default:
      return false;  // ok/echo/hi after the handshake: harmless
  }
}

std::size_t SocketcandBus::receive(std::span<CanFrame> out) noexcept {
  std::size_t n = 0;
  std::string_view msg;
  auto drain = [&]() noexcept {
    while (n < out.size() && rx_.next(msg)) {
      if (handle(msg, &out[n])) ++n;
    }
  };
  drain();
  for (int k = 0; k < kMaxRecvPerCall && n < out.size() && fd_ >= 0; ++k) {
    const auto w = rx_.writable();
    if (w.size == 0) break;
    const ssize_t r = ::recv(fd_, w.data, w.size, MSG_DONTWAIT);
    if (r == 0) {
      lost();
      break;
    }
    if (r < 0) {
      if (errno == EINTR) continue;
      if (errno != EAGAIN && errno != EWOULDBLOCK) lost();
      break;
    }
    rx_.commit(static_cast<std::size_t>(r));
    drain();
  }
  counters_.rx += n;
  return n;
}

std::uint32_t SocketcandBus::poll_status() noexcept {
  if (fd_ >= 0 && tx_len_ > 0) (void)flush();  // keep the queue moving on quiet ticks
  if (fd_ < 0) level_ |= busstat::kDisconnected;
  const std::uint32_t s = level_ | events_;
  events_ = 0;
  return s;
}

}  // namespace exo::hal
