// hapticctl dynamics: the PUMA 560 model at one state. Prints the joint torques of the full RNE
// and of the generated abbreviated model (double and q16_16), and the full model's H, C qd, G
// (and the abbreviated ones), as text or --json. The arm carries the exoskeleton (the rig's
// payload, puma_params.hpp); --bare-arm prints the full model without it, comparable with
// published PUMA 560 models (the abbreviated model is generated for the loaded arm only).
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "firmware/control/puma_control.hpp"
#include "firmware/control/puma_rne.hpp"
#include "host_tools/hapticctl/commands.hpp"

namespace puma = exo::control::puma;

namespace hapticctl {

namespace {

void usage(std::FILE* out) {
  std::fprintf(out,
               "usage: hapticctl dynamics --q Q1,..,Q6 [--qd QD1,..,QD6] [--qdd QDD1,..,QDD6] [--bare-arm] [--json]\n"
               "  angles in rad, rates in rad/s and rad/s^2 (default 0); prints tau = H qdd + C qd + G [N m]\n"
               "  of the full RNE and the abbreviated model (double, q16_16), and H, C qd, G, for the arm\n"
               "  carrying the 1.3 kg exoskeleton; --bare-arm: the full RNE of the arm without it\n");
}

// Six comma-separated finite numbers.
bool parse6(const char* s, puma::Vec6& v) {
  const char* p = s;
  for (int i = 0; i < 6; ++i) {
    errno = 0;
    char* end = nullptr;
    const double x = std::strtod(p, &end);
    if (end == p || errno != 0 || !std::isfinite(x)) return false;
    v[i] = x;
    p = end;
    if (i < 5) {
      if (*p != ',') return false;
      ++p;
    }
  }
  return *p == '\0';
}

void print_vec_text(const char* name, const puma::Vec6& v) {
  std::printf("%-16s", name);
  for (int i = 0; i < 6; ++i) std::printf(" %12.6f", v[i]);
  std::printf("\n");
}

// One line per row, labelled "<label> row N".
void print_mat_text(const char* label, const puma::Mat6& m) {
  for (int i = 0; i < 6; ++i) {
    char name[24];
    std::snprintf(name, sizeof name, "%s row %d", label, i + 1);
    print_vec_text(name, m.row(i).transpose());
  }
}

std::string json_vec(const puma::Vec6& v) {
  std::string s = "[";
  char buf[40];
  for (int i = 0; i < 6; ++i) {
    std::snprintf(buf, sizeof buf, "%s%.10g", i ? ", " : "", v[i]);
    s += buf;
  }
  return s + "]";
}

std::string json_mat(const puma::Mat6& m) {
  std::string s = "[";
  for (int i = 0; i < 6; ++i) s += (i ? ", " : "") + json_vec(m.row(i).transpose());
  return s + "]";
}

}  // namespace

int cmd_dynamics(int argc, char** argv) {
  puma::Vec6 q, qd = puma::Vec6::Zero(), qdd = puma::Vec6::Zero();
  bool have_q = false, json = false, bare = false;
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    auto need = [&](puma::Vec6& v) {
      if (i + 1 >= argc || !parse6(argv[i + 1], v)) {
        std::fprintf(stderr, "hapticctl dynamics: %s needs six comma-separated finite numbers\n", a);
        return false;
      }
      ++i;
      return true;
    };
    if (!std::strcmp(a, "--q")) {
      if (!need(q)) return 2;
      have_q = true;
    } else if (!std::strcmp(a, "--qd")) {
      if (!need(qd)) return 2;
    } else if (!std::strcmp(a, "--qdd")) {
      if (!need(qdd)) return 2;
    } else if (!std::strcmp(a, "--json")) {
      json = true;
    } else if (!std::strcmp(a, "--bare-arm")) {
      bare = true;
    } else if (!std::strcmp(a, "--help") || !std::strcmp(a, "-h")) {
      usage(stdout);
      return 0;
    } else {
      std::fprintf(stderr, "hapticctl dynamics: unknown argument '%s'\n", a);
      usage(stderr);
      return 2;
    }
  }
  if (!have_q) {
    usage(stderr);
    return 2;
  }
  if (bare) {
    puma::RneOptions opt;
    opt.payload = false;
    const puma::Vec6 tau = puma::rne(q, qd, qdd, opt);
    const puma::Mat6 H = puma::mass_matrix(q, true, false);
    const puma::Vec6 C = puma::coriolis(q, qd, false), G = puma::gravity(q, false);
    if (json) {
      std::printf("{\"q\": %s, \"qd\": %s, \"qdd\": %s, \"payload\": false,\n", json_vec(q).c_str(),
                  json_vec(qd).c_str(), json_vec(qdd).c_str());
      std::printf(" \"full\": {\"tau\": %s, \"H\": %s, \"Cqd\": %s, \"G\": %s}}\n", json_vec(tau).c_str(),
                  json_mat(H).c_str(), json_vec(C).c_str(), json_vec(G).c_str());
      return 0;
    }
    std::printf("PUMA 560 dynamics, bare arm (no payload; N m; H in kg m^2, rotor inertia included)\n");
    print_vec_text("tau full RNE", tau);
    print_vec_text("C qd", C);
    print_vec_text("G", G);
    print_mat_text("H", H);
    return 0;
  }
  const puma::Vec6 tau_full = puma::rne(q, qd, qdd);
  const puma::Vec6 tau_abbr = puma::abbrev_torque(q, qd, qdd);
  const puma::Vec6 tau_q16 = puma::abbrev_torque_q16(q, qd, qdd);
  const puma::Mat6 H = puma::mass_matrix(q), Ha = puma::abbrev_mass_matrix(q);
  const puma::Vec6 C = puma::coriolis(q, qd), Ca = puma::abbrev_coriolis(q, qd);
  const puma::Vec6 G = puma::gravity(q), Ga = puma::abbrev_gravity(q);
  if (json) {
    std::printf("{\"q\": %s, \"qd\": %s, \"qdd\": %s, \"payload\": true,\n", json_vec(q).c_str(),
                json_vec(qd).c_str(), json_vec(qdd).c_str());
    std::printf(" \"full\": {\"tau\": %s, \"H\": %s, \"Cqd\": %s, \"G\": %s},\n", json_vec(tau_full).c_str(),
                json_mat(H).c_str(), json_vec(C).c_str(), json_vec(G).c_str());
    std::printf(" \"abbrev\": {\"tau\": %s, \"H\": %s, \"Cqd\": %s, \"G\": %s},\n", json_vec(tau_abbr).c_str(),
                json_mat(Ha).c_str(), json_vec(Ca).c_str(), json_vec(Ga).c_str());
    std::printf(" \"abbrev_q16_16\": {\"tau\": %s}}\n", json_vec(tau_q16).c_str());
    return 0;
  }
  std::printf("PUMA 560 dynamics with the 1.3 kg exoskeleton (N m; H in kg m^2, rotor inertia included)\n");
  print_vec_text("tau full RNE", tau_full);
  print_vec_text("tau abbrev", tau_abbr);
  print_vec_text("tau abbrev q16", tau_q16);
  print_vec_text("C qd", C);
  print_vec_text("C qd abbrev", Ca);
  print_vec_text("G", G);
  print_vec_text("G abbrev", Ga);
  print_mat_text("H", H);
  print_mat_text("H abbrev", Ha);
  return 0;
}

}  // namespace hapticctl
