#include "exo/core/telemetry.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "exo/core/csv_logger.hpp"

namespace {
using namespace exo::core;

struct Rec {
  double t_s;
  float gain;
  std::int64_t tick;
  std::uint32_t status;
  bool ok;
  double theta_rad[2];
};
inline constexpr std::array kRecFields{
    EXO_TELEMETRY_FIELD(Rec, t_s, "s"),  EXO_TELEMETRY_FIELD(Rec, gain, "N.m/rad"),
    EXO_TELEMETRY_FIELD(Rec, tick, "-"), EXO_TELEMETRY_FIELD(Rec, status, ""),
    EXO_TELEMETRY_FIELD(Rec, ok, "-"),   EXO_TELEMETRY_FIELD(Rec, theta_rad, "rad")};

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  return out;
}

TEST(Telemetry, DescriptorDerivesKindsOffsetsAndHeader) {
  EXPECT_EQ(kRecFields[0].kind, FieldKind::f64);
  EXPECT_EQ(kRecFields[1].kind, FieldKind::f32);
  EXPECT_EQ(kRecFields[2].kind, FieldKind::i64);
  EXPECT_EQ(kRecFields[3].kind, FieldKind::u32);
  EXPECT_EQ(kRecFields[4].kind, FieldKind::boolean);
  EXPECT_EQ(kRecFields[5].count, 2u);
  EXPECT_EQ(kRecFields[5].offset, offsetof(Rec, theta_rad));
  EXPECT_TRUE(fields_fit(kRecFields, sizeof(Rec)));
  EXPECT_FALSE(fields_fit(kRecFields, sizeof(Rec) - 1));
  EXPECT_EQ(csv_header(kRecFields),
            "t_s [s],gain [N.m/rad],tick [-],status [-],ok [-],theta_rad[0] [rad],"
            "theta_rad[1] [rad]");
}

TEST(Telemetry, RowsReadBackToTheSameBits) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1e6, 1e6);
  for (int i = 0; i < 1000; ++i) {
    Rec r{u(rng),
          static_cast<float>(u(rng)),
          -static_cast<std::int64_t>(i) * 1'000'000'007,
          static_cast<std::uint32_t>(i) * 2654435761u,
          i % 2 == 0,
          {u(rng) * 1e-9, 1.0 / 3.0}};
    std::string row;
    append_csv_row(row, kRecFields, &r);
    const auto c = split(row);
    ASSERT_EQ(c.size(), 7u);
    EXPECT_EQ(std::strtod(c[0].c_str(), nullptr), r.t_s);
    EXPECT_EQ(std::strtof(c[1].c_str(), nullptr), r.gain);
    EXPECT_EQ(std::strtoll(c[2].c_str(), nullptr, 10), r.tick);
    EXPECT_EQ(std::strtoul(c[3].c_str(), nullptr, 10), r.status);
    EXPECT_EQ(c[4], r.ok ? "1" : "0");
    EXPECT_EQ(std::strtod(c[5].c_str(), nullptr), r.theta_rad[0]);
    EXPECT_EQ(std::strtod(c[6].c_str(), nullptr), r.theta_rad[1]);
  }
}

TEST(Telemetry, LoggerThreadWritesEveryPushedRecordInOrder) {
  auto ch = std::make_unique<TelemetryChannel<Rec, 256>>();
  const auto path = std::filesystem::temp_directory_path() / "exo_telemetry_test.csv";
  std::uint64_t pushed = 0;
  {
    CsvLogger<Rec, 256> log(*ch, kRecFields, path.string(), 1000.0);
    log.start();
    for (int i = 0; i < 5000; ++i) {
      Rec r{i * 1e-3, 0.5f, i, 0, true, {0.0, 0.0}};
      // Producer retries when full, so nothing is dropped and the order is checkable.
      while (!ch->push(r)) {
      }
      ++pushed;
    }
    log.stop();
    EXPECT_EQ(log.rows(), pushed);
  }
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("t_s [s],", 0), 0u);
  std::int64_t n = 0;
  while (std::getline(in, line)) {
    const auto c = split(line);
    ASSERT_EQ(std::strtoll(c[2].c_str(), nullptr, 10), n);
    ++n;
  }
  EXPECT_EQ(n, 5000);
  std::filesystem::remove(path);
}

TEST(Telemetry, FullChannelDropsAndCounts) {
  TelemetryChannel<Rec, 4> ch;
  Rec r{};
  for (int i = 0; i < 10; ++i) ch.push(r);
  EXPECT_EQ(ch.size(), 4u);
  EXPECT_EQ(ch.dropped(), 6u);
}

}  // namespace
