// CanBus over TCP speaking socketcand's raw mode: reaches a real socketcand daemon on a board
// or `exo canhub` (the cross-process virtual bus), where python-can can join as a peer.
//
// open() is non-RT and blocking (bounded by a timeout): connect, "< hi >", "< open <bus> >",
// "< ok >", "< rawmode >", "< ok >", then "< echo >" and wait for its echo, so that every frame
// after open() returns is a raw-mode frame (and `exo canhub` knows this client has finished its
// handshake reads). After open() the socket is O_NONBLOCK with TCP_NODELAY.
//
// RT side (send/receive/poll_status): no allocation, no blocking. send() formats into a fixed
// transmit buffer and flushes it with MSG_DONTWAIT; if the buffer is full (peer or kernel
// queue backed up) the frame is dropped with kTxOverflow, never partially written. receive()
// does at most kMaxRecvPerCall non-blocking recv() calls into a fixed stream buffer and parses
// at most out.size() frames; the rest stays buffered for the next tick. A closed or reset
// connection reports kDisconnected (level) and send() fails.
//
// Receive stamps: by default the frame is restamped with CLOCK_MONOTONIC when parsed, so the
// candump log of `exo run` has one time base; Options::remote_stamps keeps the server's stamp.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "exo/hal/can_bus.hpp"
#include "exo/hal/socketcand_protocol.hpp"

namespace exo::hal {

struct SocketcandEndpoint {
  std::string host = "127.0.0.1";  // numeric IPv4 (no DNS on the controller)
  std::uint16_t port = 29536;      // socketcand's default port
  std::string channel = "can0";    // bus name for "< open >"
};

// "host:port" or ":port" / "port" (host 127.0.0.1). Returns false with a reason.
bool parse_endpoint(std::string_view text, SocketcandEndpoint& ep, std::string* err = nullptr);

class SocketcandBus final : public CanBus {
 public:
  struct Options {
    int timeout_ms = 3000;       // connect + handshake deadline
    bool remote_stamps = false;  // keep the server's "<sec>.<usec>" as t_ns
    bool echo_sync = true;       // end the handshake with an echo round trip
  };
  static constexpr std::size_t kTxCapacity = 16384;  // bytes of "< send >" text queued
  static constexpr int kMaxRecvPerCall = 4;

  SocketcandBus() = default;
  ~SocketcandBus() override;

  bool open(const SocketcandEndpoint& ep, const Options& opt);
  bool open(const SocketcandEndpoint& ep) { return open(ep, Options{}); }
  void close() noexcept;
  bool is_open() const noexcept { return fd_ >= 0; }
  std::string_view error() const noexcept { return err_; }
  int fd() const noexcept { return fd_; }  // for poll() in non-RT owners (exo simdrive)

  bool send(const CanFrame& f) noexcept override;
  std::size_t receive(std::span<CanFrame> out) noexcept override;
  std::uint32_t poll_status() noexcept override;
  const CanBusCounters& counters() const noexcept override { return counters_; }
  std::string_view name() const noexcept override { return name_; }

  std::size_t tx_pending() const noexcept { return tx_len_; }
  std::uint64_t protocol_errors() const noexcept { return proto_errors_ + rx_.garbage(); }

 private:
  bool flush() noexcept;
  void lost() noexcept;
  bool handle(std::string_view msg, CanFrame* out) noexcept;
  bool handshake(const SocketcandEndpoint& ep, long long deadline_ms);
  bool wait_for(socketcand::Kind k, long long deadline_ms, const char* what);

  int fd_ = -1;
  std::string name_;
  std::string err_;
  Options opt_;
  socketcand::Stream rx_;
  std::array<char, kTxCapacity> tx_{};
  std::size_t tx_len_ = 0;
  std::uint32_t level_ = 0;
  std::uint32_t events_ = 0;
  std::uint64_t proto_errors_ = 0;
  CanBusCounters counters_;
};

}  // namespace exo::hal
