#include "exo/hal/virtual_can_bus.hpp"

namespace exo::hal {

VirtualCanPort::VirtualCanPort(VirtualCanNetwork& net, std::string name, std::size_t capacity)
    : net_(net), name_(std::move(name)), ring_(capacity == 0 ? 1 : capacity) {}

bool VirtualCanPort::send(const CanFrame& f) noexcept {
  if (!connected_ || net_.bus_off_) {
    ++counters_.tx_dropped;
    events_ |= busstat::kTxOverflow;
    return false;
  }
  ++counters_.tx;
  net_.broadcast(*this, f);
  return true;
}

void VirtualCanPort::deliver(const CanFrame& f) noexcept {
  if (!connected_) return;
  if (count_ == ring_.size()) {
    ++counters_.rx_dropped;
    events_ |= busstat::kRxOverflow;
    return;
  }
  ring_[(head_ + count_) % ring_.size()] = f;
  ++count_;
}

std::size_t VirtualCanPort::receive(std::span<CanFrame> out) noexcept {
  std::size_t n = 0;
  while (n < out.size() && count_ > 0) {
    out[n++] = ring_[head_];
    head_ = (head_ + 1) % ring_.size();
    --count_;
  }
  counters_.rx += n;
  return n;
}

std::uint32_t VirtualCanPort::poll_status() noexcept {
  std::uint32_t s = events_ | net_.level_;
  if (net_.bus_off_) s |= busstat::kBusOff;
  if (!connected_) s |= busstat::kDisconnected;
  events_ = 0;
  return s;
}

VirtualCanPort& VirtualCanNetwork::attach(std::string name) {
  ports_.push_back(std::make_unique<VirtualCanPort>(*this, std::move(name), capacity_));
  return *ports_.back();
}

void VirtualCanNetwork::raise_event(std::uint32_t bits) noexcept {
  for (auto& p : ports_) p->events_ |= bits;
}

void VirtualCanNetwork::broadcast(const VirtualCanPort& from, const CanFrame& f) noexcept {
  CanFrame g = f;
  g.t_ns = now_ns_;
  ++frames_;
  for (auto& p : ports_) {
    if (p.get() != &from) p->deliver(g);
  }
}

}  // namespace exo::hal
