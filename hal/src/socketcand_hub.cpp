#include "exo/hal/socketcand_hub.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>

namespace exo::hal {
namespace sc = socketcand;
namespace {
std::int64_t clock_ns(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}
}  // namespace

struct SocketcandHub::Client {
  enum class State { kNoBus, kBcm, kRaw };
  int fd = -1;
  State state = State::kNoBus;
  std::int64_t settle_until_ns = 0;  // monotonic; frames are held back before this
  bool settled = false;
  bool closing = false;  // close once the output is flushed
  sc::Stream in;
  std::string out;
};

SocketcandHub::SocketcandHub(SocketcandHubOptions o) : o_(std::move(o)) {}

SocketcandHub::~SocketcandHub() {
  for (auto& c : clients_)
    if (c->fd >= 0) ::close(c->fd);
  if (lfd_ >= 0) ::close(lfd_);
  if (log_ != nullptr) std::fclose(log_);
}

bool SocketcandHub::listen() {
  lfd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (lfd_ < 0) {
    err_ = std::string("socket: ") + std::strerror(errno);
    return false;
  }
  const int one = 1;
  (void)::setsockopt(lfd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_port = htons(o_.port);
  if (inet_pton(AF_INET, o_.bind.c_str(), &sa.sin_addr) != 1) {
    err_ = "bad bind address '" + o_.bind + "'";
    return false;
  }
  if (::bind(lfd_, reinterpret_cast<const sockaddr*>(&sa), sizeof sa) != 0 ||
      ::listen(lfd_, 16) != 0) {
    err_ = "bind/listen " + o_.bind + ":" + std::to_string(o_.port) + ": " + std::strerror(errno);
    return false;
  }
  socklen_t len = sizeof sa;
  (void)::getsockname(lfd_, reinterpret_cast<sockaddr*>(&sa), &len);
  port_ = ntohs(sa.sin_port);
  return true;
}

bool SocketcandHub::open_log(const std::string& path) {
  log_ = std::fopen(path.c_str(), "w");
  if (log_ == nullptr) err_ = "cannot write " + path + ": " + std::strerror(errno);
  return log_ != nullptr;
}

std::size_t SocketcandHub::clients() const noexcept {
  std::size_t n = 0;
  for (const auto& c : clients_) n += c->fd >= 0 && c->state == Client::State::kRaw ? 1u : 0u;
  return n;
}

void SocketcandHub::accept_all() {
  for (;;) {
    const int fd = ::accept4(lfd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) return;
    if (clients_.size() >= o_.max_clients) {
      ::close(fd);
      continue;
    }
    const int one = 1;
    (void)::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    auto c = std::make_unique<Client>();
    c->fd = fd;
    ++stats_.accepted;
    queue(*c, "< hi >");
    flush(*c);
    clients_.push_back(std::move(c));
  }
}

void SocketcandHub::queue(Client& c, std::string_view s) {
  if (c.fd >= 0) c.out.append(s);
}

void SocketcandHub::flush(Client& c) {
  std::size_t off = 0;
  while (c.fd >= 0 && off < c.out.size()) {
    const ssize_t r = ::send(c.fd, c.out.data() + off, c.out.size() - off, MSG_NOSIGNAL);
    if (r > 0) {
      off += static_cast<std::size_t>(r);
    } else if (r < 0 && errno == EINTR) {
      continue;
    } else if (r < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      break;
    } else {
      drop(c);
      return;
    }
  }
  c.out.erase(0, off);
  if (c.closing && c.out.empty()) drop(c);
}

void SocketcandHub::drop(Client& c) {
  if (c.fd >= 0) ::close(c.fd);
  c.fd = -1;
  c.out.clear();
}

void SocketcandHub::broadcast(const Client* from, const CanFrame& f0) {
  CanFrame f = f0;
  f.t_ns = clock_ns(CLOCK_REALTIME);
  ++stats_.frames_in;
  if (log_ != nullptr) {
    char line[128];
    if (format_candump(line, sizeof line, f, o_.channel) > 0) std::fprintf(log_, "%s\n", line);
  }
  char msg[96];
  std::size_t n = sc::format_frame(msg, sizeof msg - 1, f);
  if (n == 0) return;
  msg[n++] = ' ';  // separator: see the header (python-can drops one byte per batch)
  const std::int64_t now = clock_ns(CLOCK_MONOTONIC);
  for (auto& c : clients_) {
    if (c.get() == from || c->fd < 0 || c->state != Client::State::kRaw) continue;
    if (!c->settled && now >= c->settle_until_ns) c->settled = true;
    if (!c->settled || c->out.size() + n > o_.out_capacity) {
      ++stats_.frames_dropped;
      continue;
    }
    queue(*c, std::string_view(msg, n));
    ++stats_.frames_out;
  }
}

void SocketcandHub::on_message(Client& c, std::string_view text) {
  sc::Message m;
  if (!sc::parse(text, m)) {
    ++stats_.bad_messages;
    queue(c, "< error syntax >");
    return;
  }
  c.settled = c.settled || c.state == Client::State::kRaw;  // it talks: its handshake is over
  switch (m.kind) {
    case sc::Kind::kOpen:
      if (c.state != Client::State::kNoBus || m.arg != o_.channel) {
        queue(c, "< error could not open bus >");
        c.closing = true;  // socketcand terminates the connection
        return;
      }
      c.state = Client::State::kBcm;
      queue(c, "< ok >");
      return;
    case sc::Kind::kRawMode:
      if (c.state == Client::State::kNoBus) break;
      c.state = Client::State::kRaw;
      c.settled = false;
      c.settle_until_ns = clock_ns(CLOCK_MONOTONIC) + std::int64_t{o_.settle_ms} * 1'000'000;
      queue(c, "< ok >");
      return;
    case sc::Kind::kBcmMode:
      if (c.state == Client::State::kNoBus) break;
      c.state = Client::State::kBcm;
      queue(c, "< ok >");
      return;
    case sc::Kind::kEcho:
      queue(c, "< echo >");
      return;
    case sc::Kind::kSend:
    case sc::Kind::kSendRtr:
      if (c.state == Client::State::kNoBus) break;
      broadcast(&c, m.frame);
      return;
    default:
      break;
  }
  ++stats_.bad_messages;
  queue(c, "< error unknown command >");
}

void SocketcandHub::poll_once(int timeout_ms) {
  std::vector<pollfd> p;
  p.reserve(clients_.size() + 1);
  p.push_back({lfd_, POLLIN, 0});
  for (auto& c : clients_)
    p.push_back({c->fd, static_cast<short>(POLLIN | (c->out.empty() ? 0 : POLLOUT)), 0});
  const int r = ::poll(p.data(), p.size(), timeout_ms);
  if (r > 0) {
    for (std::size_t i = 0; i < clients_.size(); ++i) {
      Client& c = *clients_[i];
      const short ev = p[i + 1].revents;
      if (c.fd < 0 || ev == 0) continue;
      if (ev & (POLLIN | POLLHUP | POLLERR)) {
        const auto w = c.in.writable();
        const ssize_t k = ::recv(c.fd, w.data, w.size, MSG_DONTWAIT);
        if (k == 0 || (k < 0 && errno != EAGAIN && errno != EINTR)) {
          drop(c);
          continue;
        }
        if (k > 0) c.in.commit(static_cast<std::size_t>(k));
        std::string_view msg;
        while (c.fd >= 0 && !c.closing && c.in.next(msg)) on_message(c, msg);
      }
    }
    if (p[0].revents & POLLIN) accept_all();
  }
  for (auto& c : clients_)
    if (c->fd >= 0 && !c->out.empty()) flush(*c);
  std::erase_if(clients_, [](const std::unique_ptr<Client>& c) { return c->fd < 0; });
  if (log_ != nullptr) std::fflush(log_);
}

void SocketcandHub::run(const std::atomic<bool>& stop) {
  while (!stop.load(std::memory_order_relaxed)) poll_once(20);
}

}  // namespace exo::hal
