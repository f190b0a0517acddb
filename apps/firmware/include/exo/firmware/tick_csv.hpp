// CSV export of TickRecords: one column per signal, units in the header ("name [unit]"), so
// PlotJuggler and pandas open it as it is. Non-RT only (buffered stdio).
#pragma once

#include <cstdio>
#include <filesystem>

#include "exo/strategy/tick_record.hpp"

namespace exo::firmware {

class TickCsvWriter {
 public:
  explicit TickCsvWriter(const std::filesystem::path& file);
  ~TickCsvWriter();
  TickCsvWriter(const TickCsvWriter&) = delete;
  TickCsvWriter& operator=(const TickCsvWriter&) = delete;
  void write(const exo::strategy::TickRecord& r);
  std::uint64_t rows() const noexcept { return rows_; }

 private:
  std::FILE* f_ = nullptr;
  std::uint64_t rows_ = 0;
};

}  // namespace exo::firmware
