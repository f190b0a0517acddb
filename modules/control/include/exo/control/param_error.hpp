// Error thrown by the validate() of every control parameter struct. It is an
// std::invalid_argument whose message names the table, the field, the value and the rule; field()
// lets a config loader point at the offending key's file:line.
#pragma once

#include <stdexcept>
#include <string>

namespace exo::control {

class InvalidParam : public std::invalid_argument {
 public:
  InvalidParam(std::string field, const std::string& msg)
      : std::invalid_argument(msg), field_(std::move(field)) {}
  const std::string& field() const noexcept { return field_; }

 private:
  std::string field_;
};

// Throws InvalidParam: "<table>.<field> = <value>: <rule>".
[[noreturn]] void throw_invalid(const char* table, const char* field, double value,
                                const std::string& rule);

}  // namespace exo::control
