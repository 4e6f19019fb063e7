// Scene admission: before a scene becomes active, every primitive's stiffness and damping are
// checked against the exact stability limit (stability.hpp) for a documented worst user, times a
// documented margin. A primitive over its limit is refused with its name, field, value and limit.
//
// What counts as a stiffness (K) and damping (B) per kind:
//   wall, clay: k_npm, b_nspm;
//   button: the steepest slope of its profile, max(k_stiff, (f_detent - f_init) / x2), and b_nspm
//     (the drop at x3 lowers the force: it stores no energy and is not a stiffness);
//   yoyo: the coupling k_npm, b_nspm, checked as a wall (the finger never feels more than the
//     coupling spring: the yo-yo mass only softens it);
//   mass: rendered by the PUMA in one of its admittance modes, not by the coil (PumaArmModel).
//
// K_max(B) is tabulated once at init (no heap; a bisection from scratch costs ~0.3 ms per point, far
// over a task budget; each point starts from its neighbour's limit, k_max_near) on a grid of B; admission interpolates it (kAdmissionTableDerate below). The one
// verdict: the firmware and hapticctl (check, push, stability) all call admit() on this table.
#pragma once
#include <array>
#include <cstddef>

#include "firmware/control/scene.hpp"
#include "firmware/control/stability.hpp"

namespace exo::control {

// The documented worst user (docs/control.md): a light, relaxed fingertip. With these values the
// analysis reproduces the dissertation's Fig. 4-15 ordering (20 N/cm stable, 40 N/cm unstable at
// 0.1 N s/cm) and admits the Fig. 5-6 wall (2333 N/m).
inline constexpr FingerModel kWorstUser{0.02, 2.5, 0.0};
// The loop as implemented: 1 kHz, finger velocity by backward difference + 5 Hz Tustin low-pass
// (filters.hpp), and 0.25 ms from the PSD read to the coil DAC write (the task budgets of
// read_exo .. control_haptics in tasks.cpp).
inline constexpr LoopModel kLoopAsImplemented{1e-3, 5.0, 0.25e-3};
inline constexpr double kAdmissionMargin = 0.8;
// The table (below) interpolates K_max linearly between its grid points, derated by
// kAdmissionTableDerate so that it never reads above the exact limit; it reads at most
// kAdmissionTableErrorMax under it for B up to the last grid point with a stable K (79.9 N s/m;
// above it the table admits no coil primitive): the price of one verdict on both sides.
inline constexpr double kAdmissionTableDerate = 0.002;
inline constexpr double kAdmissionTableErrorMax = 0.003;  // measured 0.21 % (at B 43.5 N s/m)
// The floor an admission-overriding test scene's mass is raised to (firmware/app/puma.cpp).
inline constexpr double kMinAdmittanceMassKg = 2.0;

// The PUMA's admittance modes (dissertation section 3.2). The arm runs computed torque with the
// outer PD of eq. 3.2 (kp, kv: puma_control.hpp's CtConfig defaults, a test holds them equal), so
// each mode passes the hand's force straight through to a commanded acceleration with a gain G:
//   acceleration (eq. 3.6)       a = F / M        G = 1 / M
//   velocity (eq. 3.9-3.10)      a = Kv F / B     G = Kv / B   (the velocity reference's error)
//   position, dual_loop (3.13)   a = Kp F / K     G = Kp / K   (the position reference's error)
// The user's hand and forearm move with the grip as a mass m_u [A]; the F/T reading that sets a
// period's target carries that mass's reaction to the previous period's acceleration, so G m_u
// is a loop gain per control period with a pole at -G m_u: the mode is stable only while G m_u < 1,
// and admission asks G m_u <= margin. With m_u = 2 kg this is the dissertation's mass limit (a
// 2 kg mass drove the arm into limit cycles, Fig. 3-11; 5 kg was stable, Fig. 3-10), and it says
// why rate control needs "a large virtual damping" (section 3.2.2) and position control a stiff K.
struct PumaArmModel {
  double user_mass_kg = 2.0;  // [A] hand and forearm moving with a firm grip (Tsuji et al., Fig. 3-4)
  double kp_per_s2 = 900.0;   // CtConfig::kp_per_s2
  double kv_per_s = 60.0;     // CtConfig::kv_per_s
  bool operator==(const PumaArmModel&) const = default;
};

// The feedthrough gain G of a mass primitive's mode [1/kg], its field, and the field's limit
// (at the margin): M >= m_u / margin, B >= Kv m_u / margin, K >= Kp m_u / margin.
struct PumaModeLimit {
  double gain_per_kg = 0.0;
  const char* field = "mass_kg";
  double value = 0.0;
  double min_value = 0.0;
};
PumaModeLimit puma_mode_limit(const MassParams& m, const PumaArmModel& arm, double margin);

struct AdmissionConfig {
  FingerModel user = kWorstUser;
  LoopModel loop = kLoopAsImplemented;
  double margin = kAdmissionMargin;
  PumaArmModel arm{};
  bool operator==(const AdmissionConfig&) const = default;
};

// The stiffness and damping a primitive presents to the finger (see the table above).
struct PrimitiveLoad {
  bool coil = true;  // false: not rendered by the coil (mass)
  double k_npm = 0.0;
  double b_nspm = 0.0;
  const char* k_field = "k_npm";
};
PrimitiveLoad primitive_load(const Primitive& p);

class AdmissionTable {
 public:
  static constexpr std::size_t kPoints = 48;
  // Tabulates K_max on B in [0, SceneLimits::kMaxDampingNspm] (quadratic spacing: fine near 0).
  void build(const AdmissionConfig& cfg);
  bool built() const { return built_; }
  // Limit on K for the damping b (before the margin); conservative between grid points.
  double k_max(double b_nspm) const;
  const AdmissionConfig& config() const { return cfg_; }
  double grid_b(std::size_t i) const { return b_[i]; }
  double grid_k(std::size_t i) const { return k_[i]; }

 private:
  AdmissionConfig cfg_{};
  std::array<double, kPoints> b_{};
  std::array<double, kPoints> k_{};
  bool built_ = false;
};

// Per-primitive report (hapticctl stability prints it).
struct PrimitiveVerdict {
  bool checked = false;  // false for primitives the coil does not render
  double k_npm = 0.0, b_nspm = 0.0;
  double k_max_npm = 0.0;       // exact (or tabulated) limit at b
  double k_allowed_npm = 0.0;   // margin * k_max
  double eq434_npm = 0.0, colgate_brown_npm = 0.0;
  bool ok = true;
};

// Exact admission (bisection per primitive): the analysis (hapticctl stability with its options,
// tests). Not a verdict on a scene: that is admit() against the image's table.
SceneError admit_exact(const Scene& s, const AdmissionConfig& cfg, std::array<PrimitiveVerdict, kMaxPrimitives>* out);
// The admission: against the table, O(1) per primitive, no heap. The one verdict the firmware
// gives (in a task) and hapticctl check / push / stability give offline, on the same table.
SceneError admit(const Scene& s, const AdmissionTable& t, std::array<PrimitiveVerdict, kMaxPrimitives>* out = nullptr);
// The image's table: AdmissionConfig{} (the image builds its own from HapticsConfig, which a test
// holds equal to it), built on the first call. For the host tools.
const AdmissionTable& image_admission_table();

}  // namespace exo::control
