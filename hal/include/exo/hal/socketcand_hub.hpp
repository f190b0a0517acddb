// A socketcand server with one virtual CAN bus and no kernel CAN behind it: `exo canhub`.
// Several clients (SocketcandBus, python-can's `socketcand` interface, socketcandcl) connect
// over TCP; every frame a client sends ("< send >") is delivered to every other raw-mode client
// ("< frame >"), stamped with CLOCK_REALTIME like socketcand's SO_TIMESTAMP, as on a CAN bus
// where a node does not hear its own frames. Optionally logs every frame in candump format.
//
// Protocol as socketcand: "< hi >" on accept, "< open <bus> >" -> "< ok >" (only the configured
// bus name, otherwise "< error ... >" and close), "< rawmode >" / "< bcmmode >" -> "< ok >",
// "< echo >" echoed, "< send >" accepted in both modes, unknown commands ->
// "< error unknown command >". Frames go only to raw-mode clients.
//
// Two concessions to python-can 4.1's socketcand client, which reads "< ok >" with one
// recv(256) and compares it for equality, and drops a byte after each recv batch:
//  * settle: a client gets frames only settle_ms after its "< rawmode >" ok, or as soon as it
//    sends a command (SocketcandBus sends "< echo >" at once), so "< ok >" arrives alone;
//  * every "< frame >" is followed by one space (allowed whitespace between messages).
//
// Non-RT: runs in its own process (or a test thread); uses poll() and std containers.
#pragma once

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "exo/hal/can_frame.hpp"
#include "exo/hal/socketcand_protocol.hpp"

namespace exo::hal {

struct SocketcandHubOptions {
  std::string bind = "127.0.0.1";
  std::uint16_t port = 29536;  // 0 = ephemeral (read it back with port())
  std::string channel = "can0";
  int settle_ms = 200;
  std::size_t max_clients = 32;
  std::size_t out_capacity = 1 << 20;  // bytes queued per slow client before frames drop
};

struct SocketcandHubStats {
  std::uint64_t accepted = 0;
  std::uint64_t frames_in = 0;       // "< send >" accepted
  std::uint64_t frames_out = 0;      // "< frame >" queued to clients
  std::uint64_t frames_dropped = 0;  // to slow clients (out_capacity) or settling clients
  std::uint64_t bad_messages = 0;    // malformed or unknown
};

class SocketcandHub {
 public:
  explicit SocketcandHub(SocketcandHubOptions o);
  ~SocketcandHub();
  SocketcandHub(const SocketcandHub&) = delete;
  SocketcandHub& operator=(const SocketcandHub&) = delete;

  bool listen();
  std::uint16_t port() const noexcept { return port_; }
  const std::string& error() const noexcept { return err_; }
  // candump log ("(sec.usec) <channel> <id>#<data>"), flushed once per poll_once().
  bool open_log(const std::string& path);

  // Service all sockets once, waiting at most timeout_ms for activity.
  void poll_once(int timeout_ms);
  // Until stop is set.
  void run(const std::atomic<bool>& stop);

  std::size_t clients() const noexcept;  // connected, raw mode
  const SocketcandHubStats& stats() const noexcept { return stats_; }

 private:
  struct Client;
  void accept_all();
  void on_message(Client& c, std::string_view msg);
  void broadcast(const Client* from, const CanFrame& f);
  void queue(Client& c, std::string_view s);
  void flush(Client& c);
  void drop(Client& c);

  SocketcandHubOptions o_;
  int lfd_ = -1;
  std::uint16_t port_ = 0;
  std::string err_;
  std::vector<std::unique_ptr<Client>> clients_;
  std::FILE* log_ = nullptr;
  SocketcandHubStats stats_;
};

}  // namespace exo::hal
