// Flight recorder for `exo replay`: every tick's inputs and outputs of the strategy tick, and
// every policy message the RT side consumed, as fixed-size POD records in one binary file.
//
// What AssistTick reads from outside, and where it is in the log:
//   start(first)       the first SensorFrame            ReplayTick::flags & kStarted
//   step(in, ti, ..)   SensorFrame + TickInputs         ReplayTick::in, tick, hal_status, ...
//   ch.policies        learner -> RT messages            ReplayPolicy records (FIFO order), and
//                                                        ReplayTick::flags & kPolicyTaken at the
//                                                        tick that popped one
//   ch.reports.empty() learner heartbeat (advisory only: learner_stalled(), never the command)
//   AssistConfig       constructor argument              raw bytes after the header
// Outputs compared bit for bit by the replay: CommandFrame (+ mode, safety state, policy id).
//
// Threads: the RT side only fills a ReplayRecord and pushes it into a ReplayRing (no allocation,
// no I/O). The non-RT side (ReplayLogger, called from LearnerTask) forwards the policy messages
// between the learner's channel and the tick's channel, logging each one before the tick can see
// it, drains the ring and writes the file. A record lost to a full ring is counted; `exo replay`
// refuses a log with drops.
//
// File layout (host byte order, host struct layout: a log replays on the build that wrote it):
//   ReplayHeader | AssistConfig bytes | info text | ReplayRecord... | ReplayRecord{kEnd}
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <type_traits>

#include "exo/core/frames.hpp"
#include "exo/core/spsc_ring.hpp"
#include "exo/strategy/assist_tick.hpp"
#include "exo/strategy/channels.hpp"
#include "exo/strategy/messages.hpp"

namespace exo::firmware {

inline constexpr std::array<char, 8> kReplayMagic{'E', 'X', 'O', 'R', 'P', 'L', 'A', 'Y'};
inline constexpr std::uint32_t kReplayVersion = 1;

enum class ReplayKind : std::uint32_t { kTick = 1, kPolicy = 2, kEnd = 3 };

// One control period as the strategy saw it and what it answered.
struct ReplayTick {
  static constexpr std::uint32_t kStarted = 1u << 0;      // start(in) ran before this step
  static constexpr std::uint32_t kPolicyTaken = 1u << 1;  // step popped one PolicyMsg
  SensorFrame in;
  CommandFrame out;
  std::uint64_t tick;
  std::uint32_t hal_status;
  std::uint32_t flags;
  std::uint8_t overrun_limit_tripped;
  std::uint8_t watchdog_ok;
  std::uint8_t mode;    // strategy Mode after the step
  std::uint8_t safety;  // SafetyState after the step
  std::uint32_t policy_id;
};

// A message handed from the learner to the tick (logged before the tick could take it).
struct ReplayPolicy {
  std::uint64_t seq;  // 0, 1, 2, ... in forwarding order
  exo::strategy::PolicyMsg msg;
};

// Written last: a log without it is truncated.
struct ReplayEnd {
  std::uint64_t ticks;
  std::uint64_t policies;
  std::uint64_t dropped;  // records lost in the ring (RT side) or in gaps seen by the writer
  std::uint64_t write_errors;
};

inline constexpr std::size_t kReplayPayload =
    std::max({sizeof(ReplayTick), sizeof(ReplayPolicy), sizeof(ReplayEnd)});

// Fixed-size record; the payload is one of the structs above, copied with memcpy.
struct ReplayRecord {
  ReplayKind kind;
  std::uint32_t payload_size;
  std::uint64_t checksum;  // FNV-1a 64 of kind, payload_size and payload (set by the writer)
  alignas(8) std::array<std::byte, kReplayPayload> payload;
};
static_assert(std::is_trivially_copyable_v<ReplayRecord>);
static_assert(std::is_trivially_copyable_v<exo::strategy::AssistConfig>,
              "the replay log stores AssistConfig as raw bytes");

struct ReplayHeader {
  std::array<char, 8> magic;
  std::uint32_t version;
  std::uint32_t header_size;
  std::uint32_t record_size;
  std::uint32_t config_size;  // sizeof(AssistConfig)
  std::uint32_t info_size;    // bytes of info text after the config
  std::uint32_t log_every;    // telemetry decimation of the run (for the CSV rewrite)
  std::uint64_t config_checksum;
  std::uint64_t info_checksum;
  std::uint64_t header_checksum;  // over the header with this field zero
};

std::uint64_t fnv1a64(const void* data, std::size_t n,
                      std::uint64_t h = 0xcbf29ce484222325ull) noexcept;
// Sets rec.checksum from the record's kind, size and payload.
void seal(ReplayRecord& rec) noexcept;
bool sealed(const ReplayRecord& rec) noexcept;

// RT side: the tick's records on their way to the writer (~2.4 MB, allocate at init).
using ReplayRing = exo::core::SpscRing<ReplayRecord, 1u << 12>;

// Non-RT side of the recorder. The tick and the learner get two Channels; this class moves the
// reports from the tick to the learner and the policies from the learner to the tick.
class ReplayLogger {
 public:
  // Throws std::runtime_error when the file cannot be written.
  ReplayLogger(const std::filesystem::path& file, const exo::strategy::AssistConfig& cfg,
               const std::string& info, std::uint32_t log_every, exo::strategy::Channels& tick_side,
               exo::strategy::Channels& learner_side, ReplayRing& ring);
  ~ReplayLogger();
  ReplayLogger(const ReplayLogger&) = delete;
  ReplayLogger& operator=(const ReplayLogger&) = delete;

  // Work waits: a report for the learner, or the ring is half full.
  bool pending() const noexcept;
  void forward_reports() noexcept;
  void forward_policies();  // logs each message, then hands it to the tick
  void drain();
  // Final drain, end record with the RT side's drop count, close. Idempotent.
  void finish(std::uint64_t rt_dropped);

  std::uint64_t ticks() const noexcept { return ticks_; }
  std::uint64_t policies() const noexcept { return policies_; }
  std::uint64_t gaps() const noexcept { return gaps_; }
  std::uint64_t write_errors() const noexcept { return write_errors_; }

 private:
  void write(ReplayRecord& rec);

  std::FILE* f_ = nullptr;
  exo::strategy::Channels& tick_;
  exo::strategy::Channels& learner_;
  ReplayRing& ring_;
  std::uint64_t ticks_ = 0, policies_ = 0, gaps_ = 0, write_errors_ = 0;
  std::uint64_t next_tick_ = 0;
  bool have_tick_ = false;
  // A message the tick's ring had no room for yet (kept in order, forwarded first next time).
  exo::strategy::PolicyMsg held_{};
  bool holding_ = false;
};

// Reads and validates a log: header, config, info, then records one by one.
class ReplayReader {
 public:
  // Throws std::runtime_error naming the problem (not a replay log, version, layout, checksum).
  explicit ReplayReader(const std::filesystem::path& file);
  ~ReplayReader();
  ReplayReader(const ReplayReader&) = delete;
  ReplayReader& operator=(const ReplayReader&) = delete;

  const ReplayHeader& header() const noexcept { return hdr_; }
  const exo::strategy::AssistConfig& config() const noexcept { return cfg_; }
  const std::string& info() const noexcept { return info_; }
  // Next record (checksum verified); false at end of file. Throws on a corrupt/short record.
  bool next(ReplayRecord& rec);
  std::uint64_t records_read() const noexcept { return n_; }
  // Byte offset of record i (tests that edit a log).
  static std::uint64_t record_offset(const ReplayHeader& h, std::uint64_t i) noexcept;

 private:
  std::FILE* f_ = nullptr;
  ReplayHeader hdr_{};
  exo::strategy::AssistConfig cfg_{};
  std::string info_;
  std::uint64_t n_ = 0;
};

struct ReplayOptions {
  std::filesystem::path out;  // non-empty: write out/ticks.csv from the replayed tick
  bool quiet = false;
};

struct ReplayResult {
  std::uint64_t ticks = 0;             // ticks compared
  std::uint64_t policies = 0;          // policy messages fed
  std::uint64_t mismatched_ticks = 0;  // ticks whose CommandFrame differs
  std::uint64_t state_mismatches = 0;  // ticks whose mode/safety/policy id differs
  bool mismatch = false;
  std::uint64_t first_tick = 0;  // first mismatch
  std::string first_field, first_logged, first_replayed;
  ReplayEnd end{};
  std::string info;
};

// Rebuilds AssistTick from the log, feeds it the logged inputs, compares every CommandFrame
// field bitwise. Throws std::runtime_error on a log it refuses (corrupt, truncated, drops).
ReplayResult replay_log(const std::filesystem::path& file, const ReplayOptions& opt);

}  // namespace exo::firmware
