// Non-blocking SDO client (expedited and segmented, upload and download) for one server node.
//
// One transfer at a time. start a transfer, feed every received frame to on_frame(), call
// poll(now) each tick for the timeout; the state moves to kDone, kAborted (abort_code() holds
// the server's or our own code) or kTimeout (we also send abort 0x05040000 to the server).
// No allocation, no blocking: usable from the RT tick (re-configuration after a drive power
// cycle) as well as from start-up.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "exo/hal/can_bus.hpp"
#include "exo/hal/canopen/sdo.hpp"

namespace exo::hal::canopen {

enum class SdoState : std::uint8_t { kIdle, kBusy, kDone, kAborted, kTimeout };

class SdoClient {
 public:
  SdoClient() = default;
  SdoClient(CanBus* bus, std::uint8_t node, std::int64_t timeout_ns) noexcept
      : bus_(bus), node_(node), timeout_ns_(timeout_ns) {}

  // Write `data` to index:sub. Expedited when len <= 4, segmented otherwise (len <= kMaxData).
  bool download(std::uint16_t index, std::uint8_t sub, std::span<const std::uint8_t> data,
                std::int64_t now_ns) noexcept;
  bool download_u32(std::uint16_t index, std::uint8_t sub, std::uint32_t v, std::size_t len,
                    std::int64_t now_ns) noexcept;
  // Read index:sub; result in data() when state() == kDone.
  bool upload(std::uint16_t index, std::uint8_t sub, std::int64_t now_ns) noexcept;

  // Returns true if the frame was this server's SDO response (consumed).
  bool on_frame(const CanFrame& f, std::int64_t now_ns) noexcept;
  void poll(std::int64_t now_ns) noexcept;
  // Abandon the transfer locally (no abort frame), e.g. after the node rebooted.
  void reset() noexcept { state_ = SdoState::kIdle; }

  SdoState state() const noexcept { return state_; }
  std::uint32_t abort_code() const noexcept { return abort_; }
  std::span<const std::uint8_t> data() const noexcept { return {buf_.data(), len_}; }
  std::uint32_t data_u32() const noexcept;
  std::uint16_t index() const noexcept { return index_; }
  std::uint8_t subindex() const noexcept { return sub_; }
  std::uint8_t node() const noexcept { return node_; }

 private:
  enum class Op : std::uint8_t { kNone, kDownInit, kDownSeg, kUpInit, kUpSeg };
  bool begin(std::uint16_t index, std::uint8_t sub, std::int64_t now_ns) noexcept;
  void send_abort(std::uint32_t code) noexcept;
  void fail(std::uint32_t code, bool tell_server) noexcept;
  bool send_request(const std::uint8_t (&b)[8]) noexcept;
  void send_next_download_segment() noexcept;

  CanBus* bus_ = nullptr;
  std::uint8_t node_ = 0;
  std::int64_t timeout_ns_ = 50'000'000;
  SdoState state_ = SdoState::kIdle;
  Op op_ = Op::kNone;
  std::uint16_t index_ = 0;
  std::uint8_t sub_ = 0;
  std::uint8_t toggle_ = 0;
  std::uint32_t abort_ = 0;
  std::int64_t deadline_ns_ = 0;
  std::int64_t now_ns_ = 0;
  std::array<std::uint8_t, sdo::kMaxData> buf_{};
  std::size_t len_ = 0;       // bytes held in buf_
  std::size_t pos_ = 0;       // segmented download: bytes already sent
  std::size_t expected_ = 0;  // segmented upload: size indicated by the server (0 = unknown)
};

}  // namespace exo::hal::canopen
