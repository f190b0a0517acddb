// Names for SDO abort codes, NMT states and EMCY codes (reported in faults and summary.json).
#include "exo/hal/canopen/cob.hpp"
#include "exo/hal/canopen/emcy.hpp"
#include "exo/hal/canopen/sdo.hpp"

namespace exo::hal::canopen {

const char* sdo_abort_name(std::uint32_t code) noexcept {
  switch (code) {
    case sdo::kToggleBit:
      return "toggle bit not alternated";
    case sdo::kTimeout:
      return "SDO protocol timed out";
    case sdo::kBadCommand:
      return "client/server command specifier not valid or unknown";
    case 0x05040002:
      return "invalid block size";
    case 0x05040003:
      return "invalid sequence number";
    case 0x05040004:
      return "CRC error";
    case sdo::kOutOfMemory:
      return "out of memory";
    case sdo::kUnsupportedAccess:
      return "unsupported access to an object";
    case sdo::kWriteOnly:
      return "attempt to read a write only object";
    case sdo::kReadOnly:
      return "attempt to write a read only object";
    case sdo::kNoObject:
      return "object does not exist in the object dictionary";
    case sdo::kNotMappable:
      return "object cannot be mapped to the PDO";
    case sdo::kPdoLength:
      return "number and length of objects to be mapped would exceed PDO length";
    case sdo::kParamIncompatible:
      return "general parameter incompatibility";
    case 0x06040047:
      return "general internal incompatibility in the device";
    case sdo::kHardwareError:
      return "access failed due to a hardware error";
    case sdo::kTypeLength:
      return "data type does not match, length of service parameter does not match";
    case sdo::kTypeTooHigh:
      return "data type does not match, length of service parameter too high";
    case sdo::kTypeTooLow:
      return "data type does not match, length of service parameter too low";
    case sdo::kNoSubindex:
      return "sub-index does not exist";
    case sdo::kValueRange:
      return "invalid value for parameter";
    case sdo::kValueTooHigh:
      return "value of parameter written too high";
    case sdo::kValueTooLow:
      return "value of parameter written too low";
    case 0x06090036:
      return "maximum value is less than minimum value";
    case 0x060A0023:
      return "resource not available: SDO connection";
    case sdo::kGeneral:
      return "general error";
    case sdo::kCannotStore:
      return "data cannot be transferred or stored to the application";
    case 0x08000021:
      return "data cannot be transferred or stored because of local control";
    case sdo::kDeviceState:
      return "data cannot be transferred or stored because of the present device state";
    case 0x08000023:
      return "object dictionary dynamic generation fails or no object dictionary is present";
    case 0x08000024:
      return "no data available";
    default:
      return "unknown abort code";
  }
}

const char* nmt_state_name(NmtState s) noexcept {
  switch (s) {
    case NmtState::kBootUp:
      return "boot-up";
    case NmtState::kStopped:
      return "stopped";
    case NmtState::kOperational:
      return "operational";
    case NmtState::kPreOperational:
      return "pre-operational";
    default:
      return "unknown";
  }
}

const char* emcy_code_name(std::uint16_t code) noexcept {
  // Specific codes first (CiA 301 Table 21, CiA 402 / EPOS4 firmware manual), then the class.
  switch (code) {
    case 0x0000:
      return "error reset or no error";
    case 0x1000:
      return "generic error";
    case 0x2310:
      return "continuous over-current";
    case 0x2320:
      return "short circuit";
    case 0x3210:
      return "DC link over-voltage";
    case 0x3220:
      return "DC link under-voltage";
    case 0x4210:
      return "excess temperature device";
    case 0x5113:
      return "supply voltage (5 V) too low";
    case 0x6100:
      return "internal software error";
    case 0x7121:
      return "motor blocked";
    case 0x7305:
      return "incremental sensor 1 fault";
    case 0x8110:
      return "CAN overrun (objects lost)";
    case 0x8120:
      return "CAN in error passive mode";
    case 0x8130:
      return "life guard or heartbeat error";
    case 0x8140:
      return "recovered from bus-off";
    case 0x8250:
      return "RPDO timeout";
    case 0x8611:
      return "following error";
    case 0xFF01:
      return "device specific";
    default:
      break;
  }
  switch (code >> 12) {
    case 0x1:
      return "generic error";
    case 0x2:
      return "current";
    case 0x3:
      return "voltage";
    case 0x4:
      return "temperature";
    case 0x5:
      return "device hardware";
    case 0x6:
      return "device software";
    case 0x7:
      return "additional modules";
    case 0x8:
      return "monitoring / communication";
    case 0x9:
      return "external error";
    case 0xF:
      return code >= 0xFF00 ? "device specific" : "additional functions";
    default:
      return "unknown emergency code";
  }
}

bool decode_emcy(const CanFrame& f, Emcy& e) noexcept {
  if (f.len != 8 || f.rtr()) return false;
  e.code = static_cast<std::uint16_t>(get_le(f.data.data(), 2));
  e.error_register = f.data[2];
  for (int i = 0; i < 5; ++i) e.vendor[i] = f.data[static_cast<std::size_t>(3 + i)];
  return true;
}

CanFrame encode_emcy(std::uint8_t node, const Emcy& e) noexcept {
  CanFrame f;
  f.id = kEmcyBase + node;
  f.len = 8;
  put_le(f.data.data(), e.code, 2);
  f.data[2] = e.error_register;
  for (int i = 0; i < 5; ++i) f.data[static_cast<std::size_t>(3 + i)] = e.vendor[i];
  return f;
}

}  // namespace exo::hal::canopen
