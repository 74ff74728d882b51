// The short-bend calibration the calibrate tests share: two superficial MCL bundles'
// stiffnesses fitted to their own tension channels.
#pragma once

#include <string>

namespace genu::calib_test {

inline constexpr const char* kMclAnterior = "subject.ligaments.mcl_anterior.stiffness_n_per_mm";
inline constexpr const char* kMclPosterior = "subject.ligaments.mcl_posterior.stiffness_n_per_mm";
inline constexpr double kTrueAnterior = 27.9, kTruePosterior = 21.1;  // the reference subject's

// Two superficial MCL bundles' stiffnesses against their own tension channels, which carry
// load over the whole 0 -> 20 deg bend. The measured values are placeholders that
// Synthesise() replaces.
inline std::string SpecText(const std::string& solver, double start_anterior,
                            double start_posterior, int max_evaluations) {
  return R"(
[calibrate]
solver = ")" +
         solver + R"("
max_evaluations = )" +
         std::to_string(max_evaluations) + R"(
[calibrate.set]
"activity.end_flexion_deg" = 20.0
"activity.duration_s" = 0.6
"activity.blend_s" = 0.1
"solver.settle" = false
[calibrate.parameters."subject.ligaments.mcl_anterior.stiffness_n_per_mm"]
lower = 5.0
upper = 80.0
start = )" +
         std::to_string(start_anterior) + R"(
scale = 27.9
[calibrate.parameters."subject.ligaments.mcl_posterior.stiffness_n_per_mm"]
lower = 5.0
upper = 80.0
start = )" +
         std::to_string(start_posterior) + R"(
scale = 21.1
[calibrate.targets.mcl_anterior]
channel = "ligament_mcl_anterior_force_N"
activity_pct = [0, 10, 20, 30, 40, 50, 60, 70, 80, 90, 100]
values = [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]
[calibrate.targets.mcl_posterior]
channel = "ligament_mcl_posterior_force_N"
weight = 2.0
activity_pct = [0, 10, 20, 30, 40, 50, 60, 70, 80, 90]
values = [0, 0, 0, 0, 0, 0, 0, 0, 0, 0]
)";
}

}  // namespace genu::calib_test
