// `exo sim --record` + `exo replay`: the replay reruns the strategy tick on the logged inputs and
// must reproduce every logged CommandFrame bit for bit; a changed input must show up as a
// mismatch, a damaged log must be refused.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "exo/firmware/replay_log.hpp"

namespace {
namespace fs = std::filesystem;
using exo::firmware::ReplayRecord;
using exo::firmware::ReplayTick;

struct Proc {
  int rc = -1;
  std::string out;
};

Proc run(const std::string& cmd) {
  Proc p;
  std::FILE* f = ::popen((cmd + " 2>&1").c_str(), "r");
  if (f == nullptr) return p;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof(buf), f)) > 0) p.out.append(buf, n);
  const int st = ::pclose(f);
  p.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return p;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// A JSON number field of summary.json (flat object, written by exo sim).
double json_num(const std::string& js, const std::string& key) {
  const std::regex re("\"" + key + "\": ([-0-9.eE+]+)");
  std::smatch m;
  if (!std::regex_search(js, m, re)) return -1.0;
  return std::stod(m[1].str());
}

std::string sim_cmd(const fs::path& out, bool record) {
  return std::string(EXO_BIN) + " sim " + EXO_CONFIG_DIR +
         "/scenarios/paper_sim.toml --duration 60 --no-plots --quiet --out " + out.string() +
         (record ? " --record" : "");
}

class Replay : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    base_ = fs::temp_directory_path() / ("exo_replay_" + std::to_string(::getpid()));
    fs::remove_all(base_);
    rec_ = run(sim_cmd(base_ / "rec", true));
    plain_ = run(sim_cmd(base_ / "plain", false));
  }
  static void TearDownTestSuite() { fs::remove_all(base_); }

  static fs::path log() { return base_ / "rec" / "replay.bin"; }
  static std::string replay(const fs::path& file, const std::string& extra = "") {
    last_ = run(std::string(EXO_BIN) + " replay " + file.string() + " " + extra);
    return last_.out;
  }
  // Index (in records) of the tick record for `tick`.
  static std::uint64_t record_of_tick(const fs::path& file, std::uint64_t tick) {
    exo::firmware::ReplayReader rd(file);
    ReplayRecord r;
    while (rd.next(r)) {
      if (r.kind != exo::firmware::ReplayKind::kTick) continue;
      ReplayTick t;
      std::memcpy(&t, r.payload.data(), sizeof(t));
      if (t.tick == tick) return rd.records_read() - 1;
    }
    return ~std::uint64_t{0};
  }
  static ReplayRecord read_at(const fs::path& file, std::uint64_t off) {
    ReplayRecord r;
    std::ifstream f(file, std::ios::binary);
    f.seekg(static_cast<std::streamoff>(off));
    f.read(reinterpret_cast<char*>(&r), sizeof(r));
    return r;
  }
  static void write_at(const fs::path& file, std::uint64_t off, const ReplayRecord& r) {
    std::fstream f(file, std::ios::binary | std::ios::in | std::ios::out);
    f.seekp(static_cast<std::streamoff>(off));
    f.write(reinterpret_cast<const char*>(&r), sizeof(r));
  }
  static exo::firmware::ReplayHeader header(const fs::path& file) {
    return exo::firmware::ReplayReader(file).header();
  }

  static inline fs::path base_;
  static inline Proc rec_, plain_, last_;
};

TEST_F(Replay, RecordedRunReplaysBitForBit) {
  ASSERT_EQ(rec_.rc, 0) << rec_.out;
  ASSERT_TRUE(fs::exists(log()));
  const std::string js = slurp(base_ / "rec" / "summary.json");
  // Recording keeps the RT path allocation-free and loses nothing.
  EXPECT_EQ(json_num(js, "allocations_in_loop"), 0.0) << js;
  EXPECT_EQ(json_num(js, "replay_dropped"), 0.0) << js;
  EXPECT_EQ(json_num(js, "replay_ticks"), 60000.0) << js;
  EXPECT_GE(json_num(js, "replay_policies"), 1.0)
      << "no policy message: the test would prove little";

  const std::string out = replay(log(), "--out " + (base_ / "rp").string());
  ASSERT_EQ(last_.rc, 0) << out;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(out, m,
                                std::regex("identical: ([0-9]+) ticks compared, ([0-9]+) "
                                           "policies fed, 0 mismatches")))
      << out;
  EXPECT_EQ(std::stoull(m[1].str()), 60000u);
  EXPECT_GE(std::stoull(m[2].str()), 1u);
  // The replayed telemetry is the logged one, byte for byte (%.17g round-trips doubles).
  const std::string a = slurp(base_ / "rec" / "ticks.csv"), b = slurp(base_ / "rp" / "ticks.csv");
  ASSERT_GT(a.size(), 100000u);
  EXPECT_TRUE(a == b) << "ticks.csv rewritten by the replay differs from the run's";
}

TEST_F(Replay, RecordingDoesNotChangeTheRun) {
  ASSERT_EQ(rec_.rc, 0) << rec_.out;
  ASSERT_EQ(plain_.rc, 0) << plain_.out;
  EXPECT_FALSE(fs::exists(base_ / "plain" / "replay.bin"));
  EXPECT_TRUE(slurp(base_ / "rec" / "ticks.csv") == slurp(base_ / "plain" / "ticks.csv"));
  EXPECT_EQ(slurp(base_ / "rec" / "cycles.csv"), slurp(base_ / "plain" / "cycles.csv"));
  const std::string r = slurp(base_ / "rec" / "summary.json");
  const std::string p = slurp(base_ / "plain" / "summary.json");
  std::printf("sim wall time, 60 s paper_sim: --record %.2f s, without %.2f s\n",
              json_num(r, "wall_s"), json_num(p, "wall_s"));
}

TEST_F(Replay, FlippedSensorBitIsAMismatchAtOrAfterThatTick) {
  ASSERT_EQ(rec_.rc, 0) << rec_.out;
  const fs::path f = base_ / "flip.bin";
  fs::copy_file(log(), f, fs::copy_options::overwrite_existing);
  constexpr std::uint64_t kTick = 30000;
  const std::uint64_t idx = record_of_tick(f, kTick);
  ASSERT_NE(idx, ~std::uint64_t{0});
  const std::uint64_t off = exo::firmware::ReplayReader::record_offset(header(f), idx);
  ReplayRecord r = read_at(f, off);
  ReplayTick t;
  std::memcpy(&t, r.payload.data(), sizeof(t));
  ASSERT_EQ(t.tick, kTick);
  std::uint64_t bits;
  std::memcpy(&bits, &t.in.joints[0].angle_rad, sizeof(bits));
  bits ^= std::uint64_t{1} << 30;  // one mantissa bit of the encoder angle (~1e-7 rad here)
  std::memcpy(&t.in.joints[0].angle_rad, &bits, sizeof(bits));
  std::memcpy(r.payload.data(), &t, sizeof(t));

  // Unsealed, the record's checksum catches it: the log is refused as corrupt.
  write_at(f, off, r);
  std::string out = replay(f);
  EXPECT_EQ(last_.rc, 2) << out;
  EXPECT_NE(out.find("corrupt"), std::string::npos) << out;

  // Resealed (a consistent log with a different input), the replay must see different commands.
  exo::firmware::seal(r);
  write_at(f, off, r);
  out = replay(f);
  EXPECT_EQ(last_.rc, 1) << out;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(out, m, std::regex("first mismatch at tick ([0-9]+), ([^:]+):")))
      << out;
  EXPECT_GE(std::stoull(m[1].str()), kTick) << out;
  std::printf("%s", out.c_str());
}

TEST_F(Replay, DamagedLogsAreRefused) {
  ASSERT_EQ(rec_.rc, 0) << rec_.out;
  const auto size = fs::file_size(log());
  const auto h = header(log());
  auto truncated = [&](std::uint64_t n, const char* name) {
    const fs::path f = base_ / name;
    fs::copy_file(log(), f, fs::copy_options::overwrite_existing);
    fs::resize_file(f, n);
    return f;
  };
  // Inside a record.
  std::string out = replay(truncated(size / 2 + 7, "cut_mid.bin"));
  EXPECT_EQ(last_.rc, 2) << out;
  EXPECT_NE(out.find("truncated"), std::string::npos) << out;
  // At a record boundary: the end record is missing.
  const std::uint64_t n_rec =
      (size - exo::firmware::ReplayReader::record_offset(h, 0)) / h.record_size;
  out = replay(truncated(exo::firmware::ReplayReader::record_offset(h, n_rec / 2), "cut.bin"));
  EXPECT_EQ(last_.rc, 2) << out;
  EXPECT_NE(out.find("no end record"), std::string::npos) << out;
  // Inside the header.
  out = replay(truncated(20, "cut_hdr.bin"));
  EXPECT_EQ(last_.rc, 2) << out;
  // Not a log at all.
  const fs::path csv = base_ / "rec" / "ticks.csv";
  out = replay(csv);
  EXPECT_EQ(last_.rc, 2) << out;
  EXPECT_NE(out.find("not an exo replay log"), std::string::npos) << out;
  // A log whose recorder dropped records (end record says so) cannot be replayed.
  {
    const fs::path f = base_ / "dropped.bin";
    fs::copy_file(log(), f, fs::copy_options::overwrite_existing);
    const std::uint64_t off = exo::firmware::ReplayReader::record_offset(h, n_rec - 1);
    ReplayRecord r = read_at(f, off);
    ASSERT_EQ(r.kind, exo::firmware::ReplayKind::kEnd);
    exo::firmware::ReplayEnd e;
    std::memcpy(&e, r.payload.data(), sizeof(e));
    e.dropped = 3;
    std::memcpy(r.payload.data(), &e, sizeof(e));
    exo::firmware::seal(r);
    write_at(f, off, r);
    out = replay(f);
    EXPECT_EQ(last_.rc, 2) << out;
    EXPECT_NE(out.find("lost 3 records"), std::string::npos) << out;
  }
}

}  // namespace
