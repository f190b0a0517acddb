// `exo replay DIR/replay.bin [--out DIR2]`: reruns the strategy tick on a flight-recorder log
// (`exo sim --record`) and checks that it reproduces every logged command bit for bit.
// Exit codes: 0 identical, 1 mismatch, 2 the log was refused (corrupt, truncated, drops).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <string>

#include "command.hpp"
#include "exo/firmware/replay_log.hpp"

namespace {
int cmd_replay(int argc, char** argv) {
  CLI::App app{"Rerun the strategy on a recorded log and compare the commands bit for bit",
               "exo replay"};
  std::string log, out;
  bool quiet = false, show_info = false;
  app.add_option("log", log, "flight-recorder log (exo sim --record writes DIR/replay.bin)")
      ->required();
  app.add_option("--out", out, "write the replayed telemetry to DIR/ticks.csv");
  app.add_flag("--info", show_info, "print the recorded run's description");
  app.add_flag("--quiet", quiet, "print nothing on success");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  exo::firmware::ReplayOptions opt;
  opt.out = out;
  opt.quiet = quiet;
  exo::firmware::ReplayResult r;
  try {
    r = exo::firmware::replay_log(log, opt);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "exo replay: refused: %s\n", e.what());
    return 2;
  }
  if (show_info) std::printf("%s\n", r.info.c_str());
  if (r.mismatch) {
    std::printf(
        "exo replay: MISMATCH: %llu ticks compared, %llu policies fed, %llu ticks with a "
        "different command, %llu with a different state\n"
        "first mismatch at tick %llu, %s: logged %s, replayed %s\n",
        static_cast<unsigned long long>(r.ticks), static_cast<unsigned long long>(r.policies),
        static_cast<unsigned long long>(r.mismatched_ticks),
        static_cast<unsigned long long>(r.state_mismatches),
        static_cast<unsigned long long>(r.first_tick), r.first_field.c_str(),
        r.first_logged.c_str(), r.first_replayed.c_str());
    return 1;
  }
  if (!quiet) {
    std::printf(
        "exo replay: identical: %llu ticks compared, %llu policies fed, 0 mismatches "
        "(CommandFrame bitwise, mode/safety/policy id)\n",
        static_cast<unsigned long long>(r.ticks), static_cast<unsigned long long>(r.policies));
  }
  return 0;
}
}  // namespace
EXO_COMMAND("replay", "rerun the strategy on a recorded log (exo sim --record), compare bitwise",
            cmd_replay);
