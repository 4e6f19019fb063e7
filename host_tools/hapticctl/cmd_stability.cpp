// hapticctl stability: the stability limits of a scene's primitives, or the exact ones of one wall.
// A scene with the default model gets the firmware's verdict (admit() on the image's table, as
// check and push); with any model option, the exact analysis of that model.
//   hapticctl stability SCENE.toml [finger/loop options] [--json]
//   hapticctl stability --k K --b B [finger/loop options] [--json]
// Finger/loop options (defaults: the documented worst user and the loop as implemented,
// firmware/control/admission.hpp): --mh KG --bh NSPM --kh NPM --dt S --filter-hz HZ --delay S
// --margin M. Exit code: 0 all admitted / stable, 1 a primitive over its limit or a bad file,
// 2 usage.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "firmware/control/admission.hpp"
#include "firmware/control/scene_toml.hpp"
#include "firmware/control/stability.hpp"
#include "firmware/core/text_file.hpp"

namespace hapticctl {

namespace {

using namespace exo::control;

void usage(std::FILE* out) {
  std::fprintf(out,
               "usage: hapticctl stability SCENE.toml [options] [--json]\n"
               "       hapticctl stability --k K_NPM --b B_NSPM [options] [--json]\n"
               "options (defaults: worst user %.3g kg, %.3g N s/m, %.3g N/m; loop %.3g s, %.3g Hz, %.3g s delay;"
               " margin %.2f):\n"
               "  --mh KG --bh NSPM --kh NPM    finger model\n"
               "  --dt S --filter-hz HZ --delay S  loop (filter 0 = none)\n"
               "  --margin M                    admission margin on K_max\n",
               kWorstUser.mass_kg, kWorstUser.damping_nspm, kWorstUser.stiffness_npm, kLoopAsImplemented.dt_s,
               kLoopAsImplemented.filter_hz, kLoopAsImplemented.delay_s, kAdmissionMargin);
}

bool number(const char* s, double& out) {
  char* end = nullptr;
  out = std::strtod(s, &end);
  return end && end != s && *end == '\0';
}

// A scene or a primitive name as a JSON string (names are plain identifiers, but be safe).
std::string json_str(const char* s) {
  std::string o = "\"";
  for (; *s; ++s) {
    if (*s == '"' || *s == '\\') o += '\\';
    if (static_cast<unsigned char>(*s) >= 0x20) o += *s;
  }
  return o + "\"";
}

}  // namespace

int cmd_stability(int argc, char** argv) {
  AdmissionConfig cfg{};
  const char* scene_path = nullptr;
  double k = -1.0, b = 0.0;
  bool have_k = false, json = false;
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    auto val = [&](double& out) {
      if (i + 1 >= argc || !number(argv[i + 1], out)) {
        std::fprintf(stderr, "hapticctl stability: %s needs a number\n", a);
        return false;
      }
      ++i;
      return true;
    };
    bool ok = true;
    if (!std::strcmp(a, "--json")) {
      json = true;
    } else if (!std::strcmp(a, "--help")) {
      usage(stdout);
      return 0;
    } else if (!std::strcmp(a, "--k")) {
      ok = val(k);
      have_k = true;
    } else if (!std::strcmp(a, "--b")) {
      ok = val(b);
    } else if (!std::strcmp(a, "--mh")) {
      ok = val(cfg.user.mass_kg);
    } else if (!std::strcmp(a, "--bh")) {
      ok = val(cfg.user.damping_nspm);
    } else if (!std::strcmp(a, "--kh")) {
      ok = val(cfg.user.stiffness_npm);
    } else if (!std::strcmp(a, "--dt")) {
      ok = val(cfg.loop.dt_s);
    } else if (!std::strcmp(a, "--filter-hz")) {
      ok = val(cfg.loop.filter_hz);
    } else if (!std::strcmp(a, "--delay")) {
      ok = val(cfg.loop.delay_s);
    } else if (!std::strcmp(a, "--margin")) {
      ok = val(cfg.margin);
    } else if (a[0] == '-') {
      std::fprintf(stderr, "hapticctl stability: unknown option %s\n", a);
      ok = false;
    } else if (!scene_path) {
      scene_path = a;
    } else {
      std::fprintf(stderr, "hapticctl stability: more than one scene file\n");
      ok = false;
    }
    if (!ok) {
      usage(stderr);
      return 2;
    }
  }
  if ((scene_path != nullptr) == have_k) {
    std::fprintf(stderr, "hapticctl stability: give a scene file or --k (not both)\n");
    usage(stderr);
    return 2;
  }
  if (!(cfg.user.mass_kg > 0) || cfg.user.damping_nspm < 0 || cfg.user.stiffness_npm < 0 || !(cfg.loop.dt_s > 0) ||
      cfg.loop.filter_hz < 0 || cfg.loop.delay_s < 0 || cfg.loop.delay_s > kMaxDelayTicks * cfg.loop.dt_s ||
      !(cfg.margin > 0) || cfg.margin > 1 || (have_k && (k < 0 || b < 0))) {
    std::fprintf(stderr, "hapticctl stability: parameters out of range (masses > 0, dampings and stiffnesses >= 0, "
                         "0 < margin <= 1, delay <= %d ticks)\n", kMaxDelayTicks);
    return 2;
  }

  if (have_k) {
    const StabilityResult r = stability_limits(cfg.user, cfg.loop, b);
    const double rho = spectral_radius(cfg.user, cfg.loop, k, b);
    const bool stable = rho >= 0 && rho < 1.0;
    if (json) {
      std::printf("{\"k_npm\": %.6g, \"b_nspm\": %.6g, \"mh_kg\": %.6g, \"bh_nspm\": %.6g, \"kh_npm\": %.6g, "
                  "\"dt_s\": %.6g, \"filter_hz\": %.6g, \"delay_s\": %.6g, \"spectral_radius\": %.9g, "
                  "\"stable\": %s, \"k_max_npm\": %.6g, \"k_allowed_npm\": %.6g, \"eq434_npm\": %.6g, "
                  "\"colgate_brown_npm\": %.6g, \"heavy_finger_npm\": %.6g}\n",
                  k, b, cfg.user.mass_kg, cfg.user.damping_nspm, cfg.user.stiffness_npm, cfg.loop.dt_s,
                  cfg.loop.filter_hz, cfg.loop.delay_s, rho, stable ? "true" : "false", r.k_max_npm,
                  cfg.margin * r.k_max_npm, r.eq434_npm, r.colgate_brown_npm,
                  2 * (cfg.user.damping_nspm + b) / cfg.loop.dt_s);
    } else {
      std::printf("finger: Mh %.4g kg, Bh %.4g N s/m, Kh %.4g N/m; loop: T %.4g s, filter %.4g Hz, delay %.4g s\n",
                  cfg.user.mass_kg, cfg.user.damping_nspm, cfg.user.stiffness_npm, cfg.loop.dt_s, cfg.loop.filter_hz,
                  cfg.loop.delay_s);
      std::printf("wall K %.6g N/m, B %.6g N s/m: spectral radius %.6f -> %s\n", k, b, rho,
                  stable ? "stable" : "UNSTABLE");
      std::printf("  K_max (exact, spectral radius) %10.1f N/m  (admitted up to %.1f with margin %.2f)\n", r.k_max_npm,
                  cfg.margin * r.k_max_npm, cfg.margin);
      std::printf("  eq. 4.34 (dissertation)        %10.1f N/m\n", r.eq434_npm);
      std::printf("  Colgate-Brown passivity        %10.1f N/m  (2 (Bh - |B|) / T)\n", r.colgate_brown_npm);
      std::printf("  heavy-finger limit             %10.1f N/m  (2 (Bh + B) / T)\n",
                  2 * (cfg.user.damping_nspm + b) / cfg.loop.dt_s);
    }
    return stable ? 0 : 1;
  }

  std::string text;
  char why[320];
  if (!exo::read_text_file(scene_path, text, why, sizeof why)) {
    std::fprintf(stderr, "hapticctl stability: %s\n", why);
    return 1;
  }
  Scene scene;
  SceneParseError pe;
  if (!parse_scene_toml(text, scene_path, scene, pe)) {
    std::fprintf(stderr, "%s\n", pe.message.data());
    return 1;
  }
  std::array<PrimitiveVerdict, kMaxPrimitives> v{};
  // With the image's model the verdict is the firmware's own (its table: what check and push
  // say); with other options the exact analysis of that model.
  const bool image_model = cfg == AdmissionConfig{};
  const SceneError e = image_model ? admit(scene, image_admission_table(), &v) : admit_exact(scene, cfg, &v);
  if (json) {
    std::printf("{\"scene\": %s, \"admitted\": %s, \"admission_override\": %s, \"margin\": %.6g, "
                "\"finger\": {\"mh_kg\": %.6g, \"bh_nspm\": %.6g, \"kh_npm\": %.6g}, "
                "\"loop\": {\"dt_s\": %.6g, \"filter_hz\": %.6g, \"delay_s\": %.6g}, \"primitives\": [",
                json_str(scene.name.data()).c_str(), e.ok() ? "true" : "false",
                scene.admission_override ? "true" : "false", cfg.margin, cfg.user.mass_kg, cfg.user.damping_nspm,
                cfg.user.stiffness_npm, cfg.loop.dt_s, cfg.loop.filter_hz, cfg.loop.delay_s);
    for (std::uint8_t i = 0; i < scene.count; ++i) {
      const Primitive& p = scene.prims[i];
      std::printf("%s{\"name\": %s, \"kind\": \"%s\", \"checked\": %s, \"ok\": %s", i ? ", " : "",
                  json_str(p.name.data()).c_str(), to_string(p.kind), v[i].checked ? "true" : "false",
                  v[i].ok ? "true" : "false");
      if (v[i].checked) {
        std::printf(", \"k_npm\": %.6g, \"b_nspm\": %.6g, \"k_max_npm\": %.6g, \"k_allowed_npm\": %.6g, "
                    "\"eq434_npm\": %.6g, \"colgate_brown_npm\": %.6g",
                    v[i].k_npm, v[i].b_nspm, v[i].k_max_npm, v[i].k_allowed_npm, v[i].eq434_npm,
                    v[i].colgate_brown_npm);
      } else if (p.kind == PrimitiveKind::kMass) {
        const PumaModeLimit l = puma_mode_limit(p.mass, cfg.arm, cfg.margin);
        std::printf(", \"mode\": \"%s\", \"field\": \"%s\", \"value\": %.6g, \"min_value\": %.6g", to_string(p.mass.mode),
                    l.field, l.value, l.min_value);
      }
      std::printf("}");
    }
    std::printf("]");
    if (!e.ok())
      std::printf(", \"refusal\": {\"primitive\": %s, \"field\": %s, \"value\": %.6g, \"limit\": %.6g, \"reason\": %s}",
                  json_str(e.primitive.data()).c_str(), json_str(e.field.data()).c_str(), e.value, e.limit,
                  json_str(e.reason.data()).c_str());
    std::printf("}\n");
  } else {
    std::printf("scene '%s' (%s): finger Mh %.4g kg, Bh %.4g N s/m, Kh %.4g N/m; loop T %.4g s, filter %.4g Hz, "
                "delay %.4g s; margin %.2f; K_max %s\n",
                scene.name.data(), scene_path, cfg.user.mass_kg, cfg.user.damping_nspm, cfg.user.stiffness_npm,
                cfg.loop.dt_s, cfg.loop.filter_hz, cfg.loop.delay_s, cfg.margin,
                image_model ? "from the image's admission table" : "exact");
    std::printf("%-16s %-7s %10s %8s %10s %10s %10s %10s  %s\n", "primitive", "kind", "K [N/m]", "B [Ns/m]",
                "K_max", "allowed", "eq. 4.34", "Colgate", "verdict");
    for (std::uint8_t i = 0; i < scene.count; ++i) {
      const Primitive& p = scene.prims[i];
      if (v[i].checked) {
        std::printf("%-16s %-7s %10.1f %8.3g %10.1f %10.1f %10.1f %10.1f  %s\n", p.name.data(), to_string(p.kind),
                    v[i].k_npm, v[i].b_nspm, v[i].k_max_npm, v[i].k_allowed_npm, v[i].eq434_npm,
                    v[i].colgate_brown_npm, v[i].ok ? "ok" : "OVER LIMIT");
      } else {
        const PumaModeLimit l = puma_mode_limit(p.mass, cfg.arm, cfg.margin);
        std::printf("%-16s %-7s  PUMA %s admittance: %s %.4g, minimum %.4g  %s\n", p.name.data(), to_string(p.kind),
                    to_string(p.mass.mode), l.field, l.value, l.min_value, v[i].ok ? "ok" : "BELOW MINIMUM");
      }
    }
    if (e.ok()) {
      std::printf("admitted\n");
    } else {
      std::printf("refused: %s.%s = %g, limit %g: %s%s\n", e.primitive.data(), e.field.data(), e.value, e.limit,
                  e.reason.data(), scene.admission_override ? " (the scene asks for an admission override)" : "");
    }
  }
  return e.ok() ? 0 : 1;
}

}  // namespace hapticctl
