// EMCY consumer side (CiA 301 §7.2.7): decode and name emergency codes.
#pragma once

#include <cstdint>

#include "exo/hal/can_frame.hpp"

namespace exo::hal::canopen {

struct Emcy {
  std::uint16_t code = 0;           // 0x0000 = error reset / no error
  std::uint8_t error_register = 0;  // object 0x1001
  std::uint8_t vendor[5] = {};
};

// False if the frame is not a well-formed EMCY (len != 8).
bool decode_emcy(const CanFrame& f, Emcy& e) noexcept;
CanFrame encode_emcy(std::uint8_t node, const Emcy& e) noexcept;
// Name of the error code class per CiA 301 Table 21 / CiA 402 ("over-current", ...).
const char* emcy_code_name(std::uint16_t code) noexcept;

}  // namespace exo::hal::canopen
