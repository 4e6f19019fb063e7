// The PUMA response detector (fault 15, firmware/app/puma.hpp): a joint's velocity change between
// two readings against what the abbreviated dynamics allow at the rig's torque limits.
#include <cmath>

#include "firmware/app/puma.hpp"
#include "firmware/control/puma_control.hpp"
#include "firmware/rig/rig.hpp"

namespace exo::app {

namespace cp = control::puma;

bool watch_puma_response(PumaResponseWatch& w, const cp::Vec6& q, std::uint64_t read_ns, bool armed, Supervisor& sup) {
  if (sup.clear_count() != w.clears_seen) {
    w.clears_seen = sup.clear_count();
    w.readings = 0;
  }
  if (!armed || !q.allFinite() || read_ns == 0 || (w.readings > 0 && read_ns <= w.ns1)) {
    w.readings = 0;
    return false;
  }
  bool jump = false;
  if (w.readings >= 2) {
    const double dt1 = static_cast<double>(read_ns - w.ns1) * 1e-9, dt0 = static_cast<double>(w.ns1 - w.ns2) * 1e-9;
    const cp::Vec6 dv = (q - w.q1) / dt1 - (w.q1 - w.q2) / dt0;
    const cp::Vec6 tau = Eigen::Map<const cp::Vec6>(rig::kPumaTorqueLimitNm.data()) + cp::abbrev_gravity(q).cwiseAbs();
    const cp::Vec6 qdd_max = 2.0 * (cp::abbrev_mass_matrix(q).inverse().cwiseAbs() * tau);
    for (unsigned j = 0; j < 6; ++j) {
      // 12 counts: at 4 the RT-clock sim latched in puma_link_lift (the hand lifting over the link) in
      // 5 of 6 fresh runs; 12 passed 4 of 4 and stays under the 64-count slip the tests inject.
      const double quant = 12.0 * std::fabs(rig::kPumaRadPerCount[j]) * (1.0 / dt1 + 1.0 / dt0);
      const double ratio = std::fabs(dv[j]) / (qdd_max[j] * 0.5 * (dt1 + dt0) + quant);
      if (ratio > w.max_ratio) w.max_ratio = ratio;
      if (ratio > 1.0) jump = true;
    }
  }
  w.q2 = w.q1;
  w.ns2 = w.ns1;
  w.q1 = q;
  w.ns1 = read_ns;
  if (w.readings < 2) ++w.readings;
  if (!jump) return false;
  w.jumps.inc();
  w.readings = 0;  // the jump is reported once; the watch restarts from the new reading
  sup.report(Fault::kPumaResponse);
  return true;
}

}  // namespace exo::app
