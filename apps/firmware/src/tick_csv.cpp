#include "exo/firmware/tick_csv.hpp"

#include <stdexcept>
#include <string>

namespace exo::firmware {

TickCsvWriter::TickCsvWriter(const std::filesystem::path& file)
    : f_(std::fopen(file.c_str(), "w")) {
  if (f_ == nullptr) throw std::runtime_error("cannot write " + file.string());
  std::fputs(
      "tick [1],t [s],theta_h [rad],theta_e [rad],theta_d [rad],dtheta_h [rad/s],"
      "dtheta_e [rad/s],force [N],torque [N.m],phase [rad],freq [Hz],amp [rad],cost [1],"
      "mode [enum],safety [enum],cycle [1],policy_id [1],amp_scale [1]\n",
      f_);
}

TickCsvWriter::~TickCsvWriter() {
  if (f_ != nullptr) std::fclose(f_);
}

void TickCsvWriter::write(const exo::strategy::TickRecord& r) {
  // %.17g round-trips doubles exactly: `exo replay` and the determinism test rely on it.
  std::fprintf(f_,
               "%llu,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%u,%u,"
               "%u,%u,%.17g\n",
               static_cast<unsigned long long>(r.tick), r.t_s, r.theta_h, r.theta_e, r.theta_d,
               r.dtheta_h, r.dtheta_e, r.force, r.torque, r.phase, r.freq, r.amp, r.cost, r.mode,
               r.safety, r.cycle, r.policy_id, r.amp_scale);
  ++rows_;
}

}  // namespace exo::firmware
