// Live view: selected TickRecord signals as one flat JSON object per UDP datagram to
// 127.0.0.1:PORT, e.g. {"t":12.345,"theta_h":0.1,"force":-0.4} — what PlotJuggler's UDP server
// (JSON protocol) reads. Non-RT only (called where the telemetry ring is drained). Sends are
// non-blocking; a failed send is counted, never fatal.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "exo/strategy/tick_record.hpp"

namespace exo::firmware {

struct UdpStreamOptions {
  std::uint16_t port = 0;                                        // 0: off
  std::string signals = "theta_h,theta_e,theta_d,force,torque";  // TickRecord field names
  double rate_hz = 50.0;                                         // 1..500, in record time t_s
};

class UdpStream {
 public:
  // Field names a datagram may carry (besides "t", always sent).
  static std::vector<std::string> signal_names();
  // Throws std::invalid_argument: unknown signal (the message lists the allowed ones), rate
  // outside 1..500 Hz, port 0, or no socket.
  explicit UdpStream(const UdpStreamOptions& opt);
  ~UdpStream();
  UdpStream(const UdpStream&) = delete;
  UdpStream& operator=(const UdpStream&) = delete;

  // Sends r when at least one period of record time has passed since the last datagram.
  void offer(const exo::strategy::TickRecord& r) noexcept;
  // The JSON object for r (no trailing newline).
  std::string json(const exo::strategy::TickRecord& r) const;

  std::uint64_t sent() const noexcept { return sent_; }
  std::uint64_t errors() const noexcept { return errors_; }
  double rate_hz() const noexcept { return rate_hz_; }

 private:
  std::size_t format(const exo::strategy::TickRecord& r, char* buf, std::size_t n) const noexcept;

  int fd_ = -1;
  std::uint16_t port_;
  double rate_hz_;
  std::vector<std::size_t> fields_;  // indices into the signal table
  double next_t_ = 0.0;
  bool first_ = true;
  std::uint64_t sent_ = 0, errors_ = 0;
};

}  // namespace exo::firmware
