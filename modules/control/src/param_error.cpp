#include "exo/control/param_error.hpp"

#include <sstream>

namespace exo::control {

void throw_invalid(const char* table, const char* field, double value, const std::string& rule) {
  std::ostringstream os;
  os << table << "." << field << " = " << value << ": " << rule;
  throw InvalidParam(field, os.str());
}

}  // namespace exo::control
