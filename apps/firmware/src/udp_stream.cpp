#include "exo/firmware/udp_stream.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace exo::firmware {

namespace {
using exo::strategy::TickRecord;

struct Signal {
  const char* name;
  double (*get)(const TickRecord&);
};

// Every TickRecord field by its name (the CSV column names without units).
constexpr Signal kSignals[] = {
    {"tick", [](const TickRecord& r) { return static_cast<double>(r.tick); }},
    {"theta_h", [](const TickRecord& r) { return r.theta_h; }},
    {"theta_e", [](const TickRecord& r) { return r.theta_e; }},
    {"theta_d", [](const TickRecord& r) { return r.theta_d; }},
    {"dtheta_h", [](const TickRecord& r) { return r.dtheta_h; }},
    {"dtheta_e", [](const TickRecord& r) { return r.dtheta_e; }},
    {"force", [](const TickRecord& r) { return r.force; }},
    {"torque", [](const TickRecord& r) { return r.torque; }},
    {"phase", [](const TickRecord& r) { return r.phase; }},
    {"freq", [](const TickRecord& r) { return r.freq; }},
    {"amp", [](const TickRecord& r) { return r.amp; }},
    {"amp_scale", [](const TickRecord& r) { return r.amp_scale; }},
    {"cost", [](const TickRecord& r) { return r.cost; }},
    {"mode", [](const TickRecord& r) { return static_cast<double>(r.mode); }},
    {"safety", [](const TickRecord& r) { return static_cast<double>(r.safety); }},
    {"cycle", [](const TickRecord& r) { return static_cast<double>(r.cycle); }},
    {"policy_id", [](const TickRecord& r) { return static_cast<double>(r.policy_id); }},
};
constexpr std::size_t kMaxDatagram = 2048;

std::string allowed_list() {
  std::string s;
  for (const auto& sig : kSignals) s += (s.empty() ? "" : ",") + std::string(sig.name);
  return s;
}
}  // namespace

std::vector<std::string> UdpStream::signal_names() {
  std::vector<std::string> v;
  for (const auto& s : kSignals) v.emplace_back(s.name);
  return v;
}

UdpStream::UdpStream(const UdpStreamOptions& opt) : port_(opt.port), rate_hz_(opt.rate_hz) {
  if (opt.port == 0) throw std::invalid_argument("--udp: port must be 1..65535");
  if (!(opt.rate_hz >= 1.0 && opt.rate_hz <= 500.0)) {
    throw std::invalid_argument("--udp-rate: must be within 1..500 Hz");
  }
  std::size_t pos = 0;
  const std::string& s = opt.signals;
  while (pos <= s.size()) {
    const std::size_t end = std::min(s.find(',', pos), s.size());
    const std::string name = s.substr(pos, end - pos);
    pos = end + 1;
    if (name.empty()) continue;
    std::size_t i = 0;
    while (i < std::size(kSignals) && name != kSignals[i].name) ++i;
    if (i == std::size(kSignals)) {
      throw std::invalid_argument("--udp-signals: unknown signal '" + name +
                                  "'; allowed: " + allowed_list());
    }
    fields_.push_back(i);
  }
  if (fields_.empty()) {
    throw std::invalid_argument("--udp-signals: no signal given; allowed: " + allowed_list());
  }
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::invalid_argument(std::string("--udp: socket: ") + std::strerror(errno));
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port_);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);  // localhost only, by design
  // Connected UDP: send() needs no address, and errors (ICMP port unreachable: nobody
  // listening yet) come back on later sends, which are counted.
  if (::connect(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof(a)) != 0) {
    const int e = errno;
    ::close(fd_);
    throw std::invalid_argument(std::string("--udp: connect: ") + std::strerror(e));
  }
}

UdpStream::~UdpStream() {
  if (fd_ >= 0) ::close(fd_);
}

std::size_t UdpStream::format(const TickRecord& r, char* buf, std::size_t n) const noexcept {
  int k = std::snprintf(buf, n, "{\"t\":%.10g", r.t_s);
  for (std::size_t f : fields_) {
    if (k < 0 || static_cast<std::size_t>(k) >= n) return 0;
    const double v = kSignals[f].get(r);
    // JSON has no NaN/Inf.
    k += std::isfinite(v) ? std::snprintf(buf + k, n - static_cast<std::size_t>(k), ",\"%s\":%.10g",
                                          kSignals[f].name, v)
                          : std::snprintf(buf + k, n - static_cast<std::size_t>(k), ",\"%s\":null",
                                          kSignals[f].name);
  }
  if (k < 0 || static_cast<std::size_t>(k) + 2 > n) return 0;
  buf[k++] = '}';
  buf[k] = '\0';
  return static_cast<std::size_t>(k);
}

std::string UdpStream::json(const TickRecord& r) const {
  char buf[kMaxDatagram];
  const std::size_t n = format(r, buf, sizeof(buf));
  return std::string(buf, n);
}

void UdpStream::offer(const TickRecord& r) noexcept {
  const double period = 1.0 / rate_hz_;
  if (!first_ && r.t_s + 1e-9 < next_t_) return;
  // A fixed schedule keeps the mean rate exact when it does not divide the record rate; after a
  // gap (or at the start) it restarts from this record.
  next_t_ = (first_ || r.t_s - next_t_ > period) ? r.t_s + period : next_t_ + period;
  first_ = false;
  char buf[kMaxDatagram];
  const std::size_t n = format(r, buf, sizeof(buf));
  if (n == 0) {
    ++errors_;
    return;
  }
  if (::send(fd_, buf, n, MSG_DONTWAIT | MSG_NOSIGNAL) == static_cast<ssize_t>(n)) {
    ++sent_;
  } else {
    ++errors_;
  }
}

}  // namespace exo::firmware
