#include "exo/firmware/replay_log.hpp"

#include <cinttypes>
#include <cstring>
#include <deque>
#include <memory>
#include <stdexcept>

#include "exo/firmware/tick_csv.hpp"

namespace exo::firmware {

namespace {
using exo::strategy::PolicyMsg;

template <class T>
void put(ReplayRecord& rec, ReplayKind kind, const T& v) noexcept {
  static_assert(std::is_trivially_copyable_v<T> && sizeof(T) <= kReplayPayload);
  rec.kind = kind;
  rec.payload_size = static_cast<std::uint32_t>(sizeof(T));
  std::memcpy(rec.payload.data(), &v, sizeof(T));
}

template <class T>
T get(const ReplayRecord& rec) {
  if (rec.payload_size != sizeof(T)) throw std::runtime_error("replay log: record size mismatch");
  T v;
  std::memcpy(&v, rec.payload.data(), sizeof(T));
  return v;
}

std::uint64_t header_checksum(ReplayHeader h) noexcept {
  h.header_checksum = 0;
  return fnv1a64(&h, sizeof(h));
}

std::string hex_double(double v) {
  std::uint64_t bits;
  std::memcpy(&bits, &v, sizeof(bits));
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.17g (0x%016" PRIx64 ")", v, bits);
  return buf;
}

std::string u64_str(std::uint64_t v) { return std::to_string(v); }
}  // namespace

std::uint64_t fnv1a64(const void* data, std::size_t n, std::uint64_t h) noexcept {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 0x100000001b3ull;
  }
  return h;
}

namespace {
std::uint64_t record_checksum(const ReplayRecord& rec) noexcept {
  std::uint64_t h = fnv1a64(&rec.kind, sizeof(rec.kind));
  h = fnv1a64(&rec.payload_size, sizeof(rec.payload_size), h);
  const std::size_t n = rec.payload_size <= kReplayPayload ? rec.payload_size : kReplayPayload;
  return fnv1a64(rec.payload.data(), n, h);
}
}  // namespace

void seal(ReplayRecord& rec) noexcept { rec.checksum = record_checksum(rec); }
bool sealed(const ReplayRecord& rec) noexcept {
  return rec.payload_size <= kReplayPayload && rec.checksum == record_checksum(rec);
}

// ---------------------------------------------------------------------------------------------
// Writer (non-RT)

ReplayLogger::ReplayLogger(const std::filesystem::path& file,
                           const exo::strategy::AssistConfig& cfg, const std::string& info,
                           std::uint32_t log_every, exo::strategy::Channels& tick_side,
                           exo::strategy::Channels& learner_side, ReplayRing& ring)
    : f_(std::fopen(file.c_str(), "wb")), tick_(tick_side), learner_(learner_side), ring_(ring) {
  if (f_ == nullptr) throw std::runtime_error("cannot write " + file.string());
  ReplayHeader h{};
  h.magic = kReplayMagic;
  h.version = kReplayVersion;
  h.header_size = sizeof(ReplayHeader);
  h.record_size = sizeof(ReplayRecord);
  h.config_size = sizeof(exo::strategy::AssistConfig);
  h.info_size = static_cast<std::uint32_t>(info.size());
  h.log_every = log_every == 0 ? 1 : log_every;
  h.config_checksum = fnv1a64(&cfg, sizeof(cfg));
  h.info_checksum = fnv1a64(info.data(), info.size());
  h.header_checksum = header_checksum(h);
  const bool ok = std::fwrite(&h, sizeof(h), 1, f_) == 1 &&
                  std::fwrite(&cfg, sizeof(cfg), 1, f_) == 1 &&
                  (info.empty() || std::fwrite(info.data(), info.size(), 1, f_) == 1);
  if (!ok) {
    std::fclose(f_);
    f_ = nullptr;
    throw std::runtime_error("cannot write " + file.string());
  }
}

ReplayLogger::~ReplayLogger() {
  if (f_ != nullptr) std::fclose(f_);  // no end record: the log reads as truncated
}

bool ReplayLogger::pending() const noexcept {
  return !tick_.reports.empty() || ring_.size() >= ReplayRing::capacity() / 2;
}

void ReplayLogger::forward_reports() noexcept {
  exo::strategy::CycleReport r;
  // The learner's ring is as large as the tick's: it only fills when the learner is gone.
  while (learner_.reports.size() < learner_.reports.capacity() && tick_.reports.try_pop(r)) {
    (void)learner_.reports.try_push(r);
  }
}

void ReplayLogger::forward_policies() {
  if (holding_) {
    if (!tick_.policies.try_push(held_)) return;
    holding_ = false;
  }
  PolicyMsg m;
  while (learner_.policies.try_pop(m)) {
    ReplayRecord rec;
    put(rec, ReplayKind::kPolicy, ReplayPolicy{policies_++, m});
    write(rec);  // in the file before the tick can take it
    if (!tick_.policies.try_push(m)) {
      held_ = m;
      holding_ = true;
      return;
    }
  }
}

void ReplayLogger::drain() {
  ReplayRecord rec;
  while (ring_.try_pop(rec)) {
    if (rec.kind == ReplayKind::kTick) {
      ReplayTick t;
      std::memcpy(&t, rec.payload.data(), sizeof(t));
      if (have_tick_ && t.tick != next_tick_) gaps_ += t.tick - next_tick_;
      have_tick_ = true;
      next_tick_ = t.tick + 1;
      ++ticks_;
    }
    write(rec);
  }
}

void ReplayLogger::finish(std::uint64_t rt_dropped) {
  if (f_ == nullptr) return;
  drain();
  ReplayRecord rec;
  put(rec, ReplayKind::kEnd, ReplayEnd{ticks_, policies_, rt_dropped + gaps_, write_errors_});
  write(rec);
  if (std::fclose(f_) != 0) ++write_errors_;
  f_ = nullptr;
}

void ReplayLogger::write(ReplayRecord& rec) {
  // Unused payload bytes are zeroed so equal runs give equal files.
  std::memset(rec.payload.data() + rec.payload_size, 0, kReplayPayload - rec.payload_size);
  seal(rec);
  if (f_ == nullptr || std::fwrite(&rec, sizeof(rec), 1, f_) != 1) ++write_errors_;
}

// ---------------------------------------------------------------------------------------------
// Reader

ReplayReader::ReplayReader(const std::filesystem::path& file) : f_(std::fopen(file.c_str(), "rb")) {
  const std::string name = file.string();
  if (f_ == nullptr) throw std::runtime_error("cannot read " + name);
  auto fail = [&](const std::string& why) {
    std::fclose(f_);
    f_ = nullptr;
    throw std::runtime_error(name + ": " + why);
  };
  if (std::fread(&hdr_, sizeof(hdr_), 1, f_) != 1) fail("too short for a replay log header");
  if (hdr_.magic != kReplayMagic) fail("not an exo replay log (bad magic)");
  if (hdr_.version != kReplayVersion) {
    fail("replay log version " + u64_str(hdr_.version) + ", this build reads " +
         u64_str(kReplayVersion));
  }
  if (hdr_.header_checksum != header_checksum(hdr_)) fail("corrupt header (checksum)");
  if (hdr_.header_size != sizeof(ReplayHeader) || hdr_.record_size != sizeof(ReplayRecord) ||
      hdr_.config_size != sizeof(exo::strategy::AssistConfig)) {
    fail("written by a build with another record layout (header " + u64_str(hdr_.header_size) +
         ", record " + u64_str(hdr_.record_size) + ", config " + u64_str(hdr_.config_size) +
         " bytes; this build: " + u64_str(sizeof(ReplayHeader)) + ", " +
         u64_str(sizeof(ReplayRecord)) + ", " + u64_str(sizeof(exo::strategy::AssistConfig)) + ")");
  }
  if (std::fread(&cfg_, sizeof(cfg_), 1, f_) != 1) fail("truncated in the configuration");
  if (fnv1a64(&cfg_, sizeof(cfg_)) != hdr_.config_checksum) fail("corrupt configuration");
  info_.resize(hdr_.info_size);
  if (hdr_.info_size > 0 && std::fread(info_.data(), info_.size(), 1, f_) != 1) {
    fail("truncated in the info text");
  }
  if (fnv1a64(info_.data(), info_.size()) != hdr_.info_checksum) fail("corrupt info text");
}

ReplayReader::~ReplayReader() {
  if (f_ != nullptr) std::fclose(f_);
}

bool ReplayReader::next(ReplayRecord& rec) {
  const std::size_t got = std::fread(&rec, 1, sizeof(rec), f_);
  if (got == 0 && std::feof(f_)) return false;
  if (got != sizeof(rec)) {
    throw std::runtime_error("replay log truncated inside record " + u64_str(n_) + " (" +
                             u64_str(got) + " of " + u64_str(sizeof(rec)) + " bytes)");
  }
  if (!sealed(rec)) throw std::runtime_error("replay log record " + u64_str(n_) + " is corrupt");
  ++n_;
  return true;
}

std::uint64_t ReplayReader::record_offset(const ReplayHeader& h, std::uint64_t i) noexcept {
  return std::uint64_t{h.header_size} + h.config_size + h.info_size + i * h.record_size;
}

// ---------------------------------------------------------------------------------------------
// Replay

ReplayResult replay_log(const std::filesystem::path& file, const ReplayOptions& opt) {
  ReplayReader rd(file);
  ReplayResult res;
  res.info = rd.info();
  auto ch = std::make_unique<exo::strategy::Channels>();
  exo::strategy::AssistTick at(rd.config(), *ch);
  std::unique_ptr<TickCsvWriter> csv;
  if (!opt.out.empty()) {
    std::filesystem::create_directories(opt.out);
    csv = std::make_unique<TickCsvWriter>(opt.out / "ticks.csv");
  }
  std::deque<PolicyMsg> queue;  // logged, not yet taken
  std::uint64_t next_seq = 0;
  bool have_end = false, started = false;
  std::uint64_t expect_tick = 0;
  ReplayRecord rec;
  CommandFrame out;
  exo::strategy::TickRecord tr{};

  auto note = [&](std::uint64_t tick, const std::string& field, const std::string& logged,
                  const std::string& replayed) {
    if (res.mismatch) return;
    res.mismatch = true;
    res.first_tick = tick;
    res.first_field = field;
    res.first_logged = logged;
    res.first_replayed = replayed;
  };

  while (rd.next(rec)) {
    if (have_end) throw std::runtime_error("replay log: records after the end record");
    switch (rec.kind) {
      case ReplayKind::kPolicy: {
        const auto p = get<ReplayPolicy>(rec);
        if (p.seq != next_seq) throw std::runtime_error("replay log: policy sequence gap");
        ++next_seq;
        queue.push_back(p.msg);
        break;
      }
      case ReplayKind::kTick: {
        const auto t = get<ReplayTick>(rec);
        if (!started) {
          if ((t.flags & ReplayTick::kStarted) == 0) {
            throw std::runtime_error("replay log does not begin at the strategy's start");
          }
          at.start(t.in);
          started = true;
          expect_tick = t.tick;
        } else if ((t.flags & ReplayTick::kStarted) != 0) {
          throw std::runtime_error("replay log: a second start at tick " + u64_str(t.tick));
        }
        if (t.tick != expect_tick) {
          throw std::runtime_error("replay log: tick " + u64_str(expect_tick) +
                                   " missing (next is " + u64_str(t.tick) + ")");
        }
        ++expect_tick;
        if ((t.flags & ReplayTick::kPolicyTaken) != 0) {
          if (queue.empty()) {
            throw std::runtime_error("replay log: tick " + u64_str(t.tick) +
                                     " took a policy that was never logged");
          }
          (void)ch->policies.try_push(queue.front());
          queue.pop_front();
          ++res.policies;
        }
        exo::strategy::AssistTick::TickInputs ti;
        ti.tick = t.tick;
        ti.hal_status = t.hal_status;
        ti.overrun_limit_tripped = t.overrun_limit_tripped != 0;
        ti.watchdog_ok = t.watchdog_ok != 0;
        out = CommandFrame{};
        at.step(t.in, ti, out, tr);
        // The learner's side of the exchange: every report is taken at once.
        exo::strategy::CycleReport rep;
        while (ch->reports.try_pop(rep)) {
        }
        ++res.ticks;
        if (csv && t.tick % rd.header().log_every == 0) csv->write(tr);

        bool bad = false;
        for (std::size_t j = 0; j < kMaxJoints; ++j) {
          if (std::memcmp(&out.torque_nm[j], &t.out.torque_nm[j], sizeof(double)) != 0) {
            note(t.tick, "torque_nm[" + u64_str(j) + "]", hex_double(t.out.torque_nm[j]),
                 hex_double(out.torque_nm[j]));
            bad = true;
          }
        }
        if (out.mode != t.out.mode) {
          note(t.tick, "mode", u64_str(static_cast<std::uint32_t>(t.out.mode)),
               u64_str(static_cast<std::uint32_t>(out.mode)));
          bad = true;
        }
        if (out.n_joints != t.out.n_joints) {
          note(t.tick, "n_joints", u64_str(t.out.n_joints), u64_str(out.n_joints));
          bad = true;
        }
        if (out.tick != t.out.tick) {
          note(t.tick, "tick", u64_str(t.out.tick), u64_str(out.tick));
          bad = true;
        }
        if (bad) ++res.mismatched_ticks;
        const auto mode = static_cast<std::uint8_t>(at.mode());
        const auto safety = static_cast<std::uint8_t>(at.supervisor().state());
        if (mode != t.mode || safety != t.safety || at.policy_id() != t.policy_id) {
          ++res.state_mismatches;
          if (!bad) {
            note(t.tick, "state (mode/safety/policy_id)",
                 u64_str(t.mode) + "/" + u64_str(t.safety) + "/" + u64_str(t.policy_id),
                 u64_str(mode) + "/" + u64_str(safety) + "/" + u64_str(at.policy_id()));
          }
        }
        break;
      }
      case ReplayKind::kEnd:
        res.end = get<ReplayEnd>(rec);
        have_end = true;
        break;
      default:
        throw std::runtime_error("replay log: unknown record kind " +
                                 u64_str(static_cast<std::uint32_t>(rec.kind)));
    }
  }
  if (!have_end) {
    throw std::runtime_error("replay log is truncated: no end record (the run did not finish)");
  }
  if (res.end.dropped > 0) {
    throw std::runtime_error("replay log lost " + u64_str(res.end.dropped) +
                             " records (recorder ring full): it cannot be replayed");
  }
  if (res.end.write_errors > 0) {
    throw std::runtime_error("replay log had " + u64_str(res.end.write_errors) + " write errors");
  }
  if (res.end.ticks != res.ticks) {
    throw std::runtime_error("replay log: end record says " + u64_str(res.end.ticks) +
                             " ticks, the file holds " + u64_str(res.ticks));
  }
  return res;
}

}  // namespace exo::firmware
