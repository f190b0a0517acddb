// Non-RT logger thread: drains a TelemetryChannel into a CSV file.
//
// The header row is generated from the record's FieldDesc array ("name [unit]" columns). The
// thread wakes at the telemetry task's rate (task table), pops everything queued and writes it
// with plain stdio; stop() drains what is left, so a run's CSV holds every record that was not
// dropped at push time. All file I/O happens here, never on the RT thread.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdio>
#include <span>
#include <stdexcept>
#include <string>
#include <thread>

#include "exo/core/telemetry.hpp"

namespace exo::core {

template <class Record, std::size_t N>
class CsvLogger {
 public:
  CsvLogger(TelemetryChannel<Record, N>& ch, std::span<const FieldDesc> fields, std::string path,
            double rate_hz = 100.0)
      : ch_(ch), fields_(fields), path_(std::move(path)), rate_hz_(rate_hz) {
    if (!fields_fit(fields_, sizeof(Record))) {
      throw std::invalid_argument("CsvLogger: field descriptor does not fit the record");
    }
  }
  ~CsvLogger() { stop(); }
  CsvLogger(const CsvLogger&) = delete;
  CsvLogger& operator=(const CsvLogger&) = delete;

  // Opens the file, writes the header and starts the thread. Throws on I/O error.
  void start() {
    f_ = std::fopen(path_.c_str(), "w");
    if (f_ == nullptr) throw std::runtime_error("CsvLogger: cannot open " + path_);
    const std::string h = csv_header(fields_) + "\n";
    std::fputs(h.c_str(), f_);
    running_.store(true, std::memory_order_release);
    thread_ = std::thread([this] { loop(); });
  }
  // Drains the channel, closes the file. Idempotent.
  void stop() {
    if (!thread_.joinable()) return;
    running_.store(false, std::memory_order_release);
    thread_.join();
    drain();
    std::fclose(f_);
    f_ = nullptr;
  }
  std::uint64_t rows() const noexcept { return rows_.load(std::memory_order_acquire); }
  const std::string& path() const noexcept { return path_; }

 private:
  void loop() {
    const auto period = std::chrono::nanoseconds(static_cast<long long>(1e9 / rate_hz_));
    while (running_.load(std::memory_order_acquire)) {
      drain();
      std::this_thread::sleep_for(period);
    }
  }
  void drain() {
    Record r;
    while (ch_.pop(r)) {
      line_.clear();
      append_csv_row(line_, fields_, &r);
      line_ += '\n';
      std::fwrite(line_.data(), 1, line_.size(), f_);
      rows_.fetch_add(1, std::memory_order_release);
    }
  }

  TelemetryChannel<Record, N>& ch_;
  std::span<const FieldDesc> fields_;
  std::string path_;
  double rate_hz_;
  std::FILE* f_ = nullptr;
  std::string line_;
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<std::uint64_t> rows_{0};
};

}  // namespace exo::core
