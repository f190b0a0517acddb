// In-process virtual CAN bus for tests and `exo run --bus virtual`.
//
// Deterministic and lock-step: there is no thread and no wall clock. A frame sent on one port is
// copied into every other attached port's receive queue at once, stamped with the network's
// time, which the owner advances with set_time_ns() (the virtual clock). Like SocketCAN without
// CAN_RAW_RECV_OWN_MSGS, a port does not receive its own frames. Priority arbitration is not
// modelled: frames are delivered in send order.
//
// Fault injection (Lely io2/vcan style): bus-off, error-state bits, unplugging a port.
//
// Not thread-safe: all ports are used from one thread (the lock-step loop).
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "exo/hal/can_bus.hpp"

namespace exo::hal {

class VirtualCanNetwork;

class VirtualCanPort final : public CanBus {
 public:
  bool send(const CanFrame& f) noexcept override;
  std::size_t receive(std::span<CanFrame> out) noexcept override;
  std::uint32_t poll_status() noexcept override;
  const CanBusCounters& counters() const noexcept override { return counters_; }
  std::string_view name() const noexcept override { return name_; }

  // Unplug / replug this node (an unplugged port neither sends nor receives).
  void set_connected(bool c) noexcept { connected_ = c; }
  bool connected() const noexcept { return connected_; }
  std::size_t pending() const noexcept { return count_; }

  VirtualCanPort(VirtualCanNetwork& net, std::string name, std::size_t capacity);

 private:
  friend class VirtualCanNetwork;
  void deliver(const CanFrame& f) noexcept;

  VirtualCanNetwork& net_;
  std::string name_;
  std::vector<CanFrame> ring_;
  std::size_t head_ = 0;
  std::size_t count_ = 0;
  std::uint32_t events_ = 0;
  bool connected_ = true;
  CanBusCounters counters_;
};

class VirtualCanNetwork {
 public:
  // queue_capacity: receive queue per port (frames). Fixed at attach time.
  explicit VirtualCanNetwork(std::size_t queue_capacity = 1024) : capacity_(queue_capacity) {}
  VirtualCanNetwork(const VirtualCanNetwork&) = delete;
  VirtualCanNetwork& operator=(const VirtualCanNetwork&) = delete;

  // Non-RT. The port lives as long as the network.
  VirtualCanPort& attach(std::string name);

  void set_time_ns(std::int64_t t) noexcept { now_ns_ = t; }
  std::int64_t now_ns() const noexcept { return now_ns_; }

  // Fault injection. Bus-off: every send fails and every port reports kBusOff until cleared.
  void set_bus_off(bool off) noexcept { bus_off_ = off; }
  bool bus_off() const noexcept { return bus_off_; }
  // Level bits (kErrorPassive, kErrorWarning) reported by every port.
  void set_error_state(std::uint32_t level_bits) noexcept { level_ = level_bits; }
  // One-shot event bits (kLostArbitration, kProtocolError) for every port's next poll.
  void raise_event(std::uint32_t bits) noexcept;

  std::uint64_t frames_on_bus() const noexcept { return frames_; }

 private:
  friend class VirtualCanPort;
  void broadcast(const VirtualCanPort& from, const CanFrame& f) noexcept;

  std::size_t capacity_;
  std::deque<std::unique_ptr<VirtualCanPort>> ports_;
  std::int64_t now_ns_ = 0;
  std::uint32_t level_ = 0;
  bool bus_off_ = false;
  std::uint64_t frames_ = 0;
};

}  // namespace exo::hal
