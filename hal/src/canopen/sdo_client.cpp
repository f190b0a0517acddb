#include "exo/hal/canopen/sdo_client.hpp"

#include "exo/hal/canopen/cob.hpp"

namespace exo::hal::canopen {

bool SdoClient::begin(std::uint16_t index, std::uint8_t sub, std::int64_t now_ns) noexcept {
  if (bus_ == nullptr || state_ == SdoState::kBusy) return false;
  index_ = index;
  sub_ = sub;
  abort_ = 0;
  toggle_ = 0;
  pos_ = 0;
  expected_ = 0;
  now_ns_ = now_ns;
  state_ = SdoState::kBusy;
  return true;
}

bool SdoClient::send_request(const std::uint8_t (&b)[8]) noexcept {
  deadline_ns_ = now_ns_ + timeout_ns_;  // every request restarts the response deadline
  CanFrame f = make_frame(kSdoRxBase + node_, 8, b);
  return bus_->send(f);
}

void SdoClient::send_abort(std::uint32_t code) noexcept {
  std::uint8_t b[8] = {0x80,
                       static_cast<std::uint8_t>(index_),
                       static_cast<std::uint8_t>(index_ >> 8),
                       sub_,
                       0,
                       0,
                       0,
                       0};
  put_le(b + 4, code, 4);
  (void)send_request(b);
}

void SdoClient::fail(std::uint32_t code, bool tell_server) noexcept {
  if (tell_server) send_abort(code);
  abort_ = code;
  state_ = code == sdo::kTimeout ? SdoState::kTimeout : SdoState::kAborted;
  op_ = Op::kNone;
}

bool SdoClient::download(std::uint16_t index, std::uint8_t sub, std::span<const std::uint8_t> data,
                         std::int64_t now_ns) noexcept {
  if (data.empty() || data.size() > sdo::kMaxData || !begin(index, sub, now_ns)) return false;
  len_ = data.size();
  for (std::size_t i = 0; i < len_; ++i) buf_[i] = data[i];
  std::uint8_t b[8] = {
      0, static_cast<std::uint8_t>(index), static_cast<std::uint8_t>(index >> 8), sub, 0, 0, 0, 0};
  if (len_ <= 4) {
    // expedited, size indicated: n = 4 - len unused bytes
    b[0] = static_cast<std::uint8_t>((sdo::kCcsInitiateDownload << 5) | ((4 - len_) << 2) | 0x3);
    for (std::size_t i = 0; i < len_; ++i) b[4 + i] = buf_[i];
  } else {
    b[0] = static_cast<std::uint8_t>((sdo::kCcsInitiateDownload << 5) | 0x1);  // s=1, e=0
    put_le(b + 4, len_, 4);
  }
  op_ = Op::kDownInit;
  if (!send_request(b)) {
    // tx queue full: retried by nobody; report as a local abort so the caller can retry.
    fail(sdo::kGeneral, false);
    return false;
  }
  return true;
}

bool SdoClient::download_u32(std::uint16_t index, std::uint8_t sub, std::uint32_t v,
                             std::size_t len, std::int64_t now_ns) noexcept {
  std::uint8_t b[4];
  put_le(b, v, 4);
  return download(index, sub, {b, len > 4 ? 4 : len}, now_ns);
}

bool SdoClient::upload(std::uint16_t index, std::uint8_t sub, std::int64_t now_ns) noexcept {
  if (!begin(index, sub, now_ns)) return false;
  len_ = 0;
  std::uint8_t b[8] = {static_cast<std::uint8_t>(sdo::kCcsInitiateUpload << 5),
                       static_cast<std::uint8_t>(index),
                       static_cast<std::uint8_t>(index >> 8),
                       sub,
                       0,
                       0,
                       0,
                       0};
  op_ = Op::kUpInit;
  if (!send_request(b)) {
    fail(sdo::kGeneral, false);
    return false;
  }
  return true;
}

void SdoClient::send_next_download_segment() noexcept {
  const std::size_t remaining = len_ - pos_;
  const std::size_t k = remaining > 7 ? 7 : remaining;
  const bool last = pos_ + k == len_;
  std::uint8_t b[8] = {};
  const auto unused = static_cast<std::uint8_t>(7 - k);  // bytes of the segment without data
  b[0] = static_cast<std::uint8_t>((sdo::kCcsDownloadSegment << 5) | (toggle_ << 4) |
                                   (unused << 1) | (last ? 1 : 0));
  for (std::size_t i = 0; i < k; ++i) b[1 + i] = buf_[pos_ + i];
  pos_ += k;
  op_ = Op::kDownSeg;
  if (!send_request(b)) fail(sdo::kGeneral, true);
}

std::uint32_t SdoClient::data_u32() const noexcept {
  return static_cast<std::uint32_t>(get_le(buf_.data(), len_ > 4 ? 4 : len_));
}

bool SdoClient::on_frame(const CanFrame& f, std::int64_t now_ns) noexcept {
  if (f.id != kSdoTxBase + node_ || f.rtr()) return false;
  if (state_ != SdoState::kBusy) return true;  // late/duplicate response: consumed, ignored
  if (f.len != 8) {
    fail(sdo::kBadCommand, true);
    return true;
  }
  now_ns_ = now_ns;
  const std::uint8_t cmd = f.data[0];
  const std::uint8_t cs = static_cast<std::uint8_t>(cmd >> 5);
  const auto idx = static_cast<std::uint16_t>(get_le(f.data.data() + 1, 2));
  const std::uint8_t sub = f.data[3];
  if (cs == sdo::kCsAbort) {
    abort_ = static_cast<std::uint32_t>(get_le(f.data.data() + 4, 4));
    state_ = SdoState::kAborted;
    op_ = Op::kNone;
    return true;
  }
  switch (op_) {
    case Op::kDownInit:
      if (cs == sdo::kScsInitiateDownload && (idx != index_ || sub != sub_)) {
        // A late answer to an earlier request (e.g. repeated after the server rebooted): not
        // ours. Ignoring it keeps the deadline running, so a lost answer still times out.
        return true;
      }
      if (cs != sdo::kScsInitiateDownload) {
        fail(sdo::kBadCommand, true);
      } else if (len_ <= 4) {
        state_ = SdoState::kDone;
        op_ = Op::kNone;
      } else {
        send_next_download_segment();
      }
      break;
    case Op::kDownSeg:
      if (cs != sdo::kScsDownloadSegment) {
        fail(sdo::kBadCommand, true);
      } else if (((cmd >> 4) & 1) != toggle_) {
        fail(sdo::kToggleBit, true);
      } else if (pos_ == len_) {
        state_ = SdoState::kDone;
        op_ = Op::kNone;
      } else {
        toggle_ ^= 1;
        send_next_download_segment();
      }
      break;
    case Op::kUpInit:
      if (cs == sdo::kScsInitiateUpload && (idx != index_ || sub != sub_)) return true;
      if (cs != sdo::kScsInitiateUpload) {
        fail(sdo::kBadCommand, true);
      } else if (cmd & 0x2) {  // expedited
        const std::size_t n = (cmd & 0x1) ? 4 - ((cmd >> 2) & 0x3) : 4;
        for (std::size_t i = 0; i < n; ++i) buf_[i] = f.data[4 + i];
        len_ = n;
        state_ = SdoState::kDone;
        op_ = Op::kNone;
      } else {
        expected_ = (cmd & 0x1) ? static_cast<std::size_t>(get_le(f.data.data() + 4, 4)) : 0;
        if (expected_ > sdo::kMaxData) {
          fail(sdo::kOutOfMemory, true);
          break;
        }
        len_ = 0;
        toggle_ = 0;
        std::uint8_t b[8] = {
            static_cast<std::uint8_t>(sdo::kCcsUploadSegment << 5), 0, 0, 0, 0, 0, 0, 0};
        op_ = Op::kUpSeg;
        if (!send_request(b)) fail(sdo::kGeneral, true);
      }
      break;
    case Op::kUpSeg: {
      if (cs != sdo::kScsUploadSegment) {
        fail(sdo::kBadCommand, true);
        break;
      }
      if (((cmd >> 4) & 1) != toggle_) {
        fail(sdo::kToggleBit, true);
        break;
      }
      const std::size_t k = 7 - ((cmd >> 1) & 0x7);
      if (len_ + k > sdo::kMaxData) {
        fail(sdo::kOutOfMemory, true);
        break;
      }
      for (std::size_t i = 0; i < k; ++i) buf_[len_ + i] = f.data[1 + i];
      len_ += k;
      if (cmd & 0x1) {  // last segment
        if (expected_ != 0 && len_ != expected_) {
          fail(sdo::kTypeLength, true);
        } else {
          state_ = SdoState::kDone;
          op_ = Op::kNone;
        }
      } else {
        toggle_ ^= 1;
        std::uint8_t b[8] = {
            static_cast<std::uint8_t>((sdo::kCcsUploadSegment << 5) | (toggle_ << 4)),
            0,
            0,
            0,
            0,
            0,
            0,
            0};
        if (!send_request(b)) fail(sdo::kGeneral, true);
      }
      break;
    }
    case Op::kNone:
      break;
  }
  return true;
}

void SdoClient::poll(std::int64_t now_ns) noexcept {
  if (state_ == SdoState::kBusy && now_ns > deadline_ns_) fail(sdo::kTimeout, true);
}

}  // namespace exo::hal::canopen
