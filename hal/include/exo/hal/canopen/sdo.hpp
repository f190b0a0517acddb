// SDO (CiA 301 §7.2.4) command specifiers and abort codes, shared by the client (master) and
// the simulated drive's server.
#pragma once

#include <cstdint>

namespace exo::hal::canopen {

namespace sdo {
// Client command specifiers (bits 7..5 of byte 0).
inline constexpr std::uint8_t kCcsDownloadSegment = 0;
inline constexpr std::uint8_t kCcsInitiateDownload = 1;
inline constexpr std::uint8_t kCcsInitiateUpload = 2;
inline constexpr std::uint8_t kCcsUploadSegment = 3;
inline constexpr std::uint8_t kCsAbort = 4;
// Server command specifiers.
inline constexpr std::uint8_t kScsUploadSegment = 0;
inline constexpr std::uint8_t kScsDownloadSegment = 1;
inline constexpr std::uint8_t kScsInitiateUpload = 2;
inline constexpr std::uint8_t kScsInitiateDownload = 3;

// Largest object the client transfers (segmented). Drive configuration needs <= 4 bytes; the
// device name upload and the tests use longer strings.
inline constexpr std::size_t kMaxData = 64;

// Abort codes (CiA 301 Table 22).
inline constexpr std::uint32_t kToggleBit = 0x05030000;
inline constexpr std::uint32_t kTimeout = 0x05040000;
inline constexpr std::uint32_t kBadCommand = 0x05040001;
inline constexpr std::uint32_t kOutOfMemory = 0x05040005;
inline constexpr std::uint32_t kUnsupportedAccess = 0x06010000;
inline constexpr std::uint32_t kWriteOnly = 0x06010001;
inline constexpr std::uint32_t kReadOnly = 0x06010002;
inline constexpr std::uint32_t kNoObject = 0x06020000;
inline constexpr std::uint32_t kNotMappable = 0x06040041;
inline constexpr std::uint32_t kPdoLength = 0x06040042;
inline constexpr std::uint32_t kParamIncompatible = 0x06040043;
inline constexpr std::uint32_t kHardwareError = 0x06060000;
inline constexpr std::uint32_t kTypeLength = 0x06070010;
inline constexpr std::uint32_t kTypeTooHigh = 0x06070012;
inline constexpr std::uint32_t kTypeTooLow = 0x06070013;
inline constexpr std::uint32_t kNoSubindex = 0x06090011;
inline constexpr std::uint32_t kValueRange = 0x06090030;
inline constexpr std::uint32_t kValueTooHigh = 0x06090031;
inline constexpr std::uint32_t kValueTooLow = 0x06090032;
inline constexpr std::uint32_t kGeneral = 0x08000000;
inline constexpr std::uint32_t kCannotStore = 0x08000020;
inline constexpr std::uint32_t kDeviceState = 0x08000022;
}  // namespace sdo

// Human-readable name of an abort code ("object does not exist in the object dictionary").
// Unknown codes give "unknown abort code". RT-safe (static strings).
const char* sdo_abort_name(std::uint32_t code) noexcept;

}  // namespace exo::hal::canopen
