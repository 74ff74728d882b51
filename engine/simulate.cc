#include "engine/simulate.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "engine/controller.h"
#include "engine/forward.h"

namespace genu {

const char* RunStatusName(RunStatus status) {
  switch (status) {
    case RunStatus::kCompleted:
      return "completed";
    case RunStatus::kNonFinite:
      return "non_finite";
    case RunStatus::kPenetration:
      return "penetration";
    case RunStatus::kFlexionError:
      return "flexion_error";
    case RunStatus::kWallTime:
      return "wall_time";
    case RunStatus::kStepTooSmall:
      return "step_too_small";
  }
  return "unknown";
}

const Channel* SimulationResult::Find(const std::string& name) const {
  for (const Channel& c : channels) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

double SimulationResult::OutcomeValue(const std::string& name) const {
  for (const Outcome& o : outcomes) {
    if (o.name == name) return o.value;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

SimulationResult Simulate(const Model& model, const std::function<void(double)>& progress) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  SimulationResult result;
  const SolverSettings& s = model.solver;
  Workspace ws(model);
  ws.time_s = 0.0;

  if (s.settle) {
    result.settle = Settle(model, ws);
  } else {
    Forward(model, ws);
  }
  // The knee starts at the desired flexion rate (zero for the ramps of flexion-driven
  // activities; a measured window may start in motion). The other speeds start at rest.
  ws.u[kKneeFlexion] = DesiredFlexion(model, 0.0).rate_deg_per_s * std::numbers::pi / 180.0;
  Forward(model, ws);

  result.channels = DeclareChannels(model);
  const int samples =
      static_cast<int>(std::ceil(model.flexion.duration_s / s.output_interval_s)) + 2;
  for (Channel& c : result.channels) c.values.reserve(samples);

  IntegratorState integrator;
  integrator.h = std::min(1e-5, s.max_step_s);
  double next_output = 0.0;
  const double period = model.controller.period_s;
  const long periods = std::lround(model.flexion.duration_s / period);
  auto fail = [&](RunStatus status, const std::string& reason) {
    result.status = status;
    result.reason = reason;
  };
  for (long k = 0; k <= periods; ++k) {
    ws.time_s = k * period;
    // The controller acts at the start of every period, from the current state. qacc is
    // linear in F_Q, so the integrator's derivative is updated without a new evaluation.
    const double force_before = ws.quadriceps_force_N;
    UpdateController(model, ws);
    if (integrator.have_derivative) {
      AddToCarriedAcceleration(model, ws.mass_factor.solve(ws.qfrc_quadriceps_unit),
                               ws.quadriceps_force_N - force_before, integrator);
    }
    if (ws.time_s >= next_output - 1e-12) {
      Forward(model, ws);
      ComputeReactions(model, ws);
      RecordSample(model, ws, result.channels);
      next_output += s.output_interval_s;
    }
    // Guards.
    std::ostringstream why;
    why.precision(4);
    if (!ws.q.allFinite() || !ws.u.allFinite()) {
      why << "state became non-finite at t = " << ws.time_s << " s";
      fail(RunStatus::kNonFinite, why.str());
      break;
    }
    for (size_t i = 0; i < ws.contact.size(); ++i) {
      if (ws.contact[i].max_depth_m > s.max_penetration_m) {
        why << model.contacts[i].name << " penetration " << ws.contact[i].max_depth_m * 1e3
            << " mm exceeds " << s.max_penetration_m * 1e3 << " mm at t = " << ws.time_s << " s";
        fail(RunStatus::kPenetration, why.str());
      }
    }
    if (result.status != RunStatus::kCompleted) break;
    if (std::abs(ws.controller.e_p) > s.max_flexion_error_deg) {
      why << "flexion error " << ws.controller.e_p << " deg exceeds " << s.max_flexion_error_deg
          << " deg at t = " << ws.time_s << " s";
      fail(RunStatus::kFlexionError, why.str());
      break;
    }
    if (elapsed() > s.max_wall_time_s) {
      why << "wall time " << elapsed() << " s exceeds " << s.max_wall_time_s
          << " s at t = " << ws.time_s << " s";
      fail(RunStatus::kWallTime, why.str());
      break;
    }
    if (progress && k % std::max<long>(1, periods / 100) == 0) progress(double(k) / periods);
    if (k == periods) break;
    const StepStatus step = Integrate(model, ws, (k + 1) * period, integrator, result.stats);
    if (step != StepStatus::kOk) {
      why << "integrator "
          << (step == StepStatus::kNonFinite ? "met a non-finite state" : "step size collapsed")
          << " at t = " << ws.time_s << " s";
      fail(step == StepStatus::kNonFinite ? RunStatus::kNonFinite : RunStatus::kStepTooSmall,
           why.str());
      break;
    }
  }
  result.wall_time_s = elapsed();
  result.outcomes = DeriveOutcomes(model, result);
  return result;
}

}  // namespace genu
