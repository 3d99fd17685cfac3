#include "sim_summary.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>

#include "output_file.h"

namespace uamp::cli {

void PrintSimulationSummary(const sim::SimulationResult& result, std::ostream& out) {
  char line[256];
  out << "simulation: " << sim::SimulationStatusName(result.status) << "\n";
  std::snprintf(line, sizeof(line), "%-3s %-10s %-4s %9s %9s %9s %9s %9s %9s\n", "#", "action", "ok",
                "pos rmse", "pos max", "att rmse", "att max", "arm rmse", "contact");
  out << line;
  out << "                    " << "      [mm]      [mm]     [deg]     [deg]     [deg]       [N]\n";
  constexpr double kDeg = 180.0 / M_PI;
  for (const sim::StepSimulation& s : result.steps) {
    const sim::TrackingErrors& t = s.tracking;
    // The message is written on its own: it can be longer than the line buffer.
    std::snprintf(line, sizeof(line), "%-3d %-10s %-4s %9.2f %9.2f %9.3f %9.3f %9.3f %9.2f  ",
                  s.index, s.action.c_str(), s.success ? "yes" : "NO", 1000 * t.position_rmse_m,
                  1000 * t.position_max_m, kDeg * t.attitude_rmse_rad, kDeg * t.attitude_max_rad,
                  kDeg * t.arm_rmse_rad, s.max_contact_force_n);
    out << line << s.message << "\n";
  }
  const sim::TrackingErrors& t = result.tracking;
  std::snprintf(line, sizeof(line),
                "simulated %.2f s in %.3f s wall (%.0fx real time); position rmse %.2f mm, attitude "
                "rmse %.3f deg\n",
                result.simulated_time_s, result.wall_time_s, result.real_time_factor,
                1000 * t.position_rmse_m, kDeg * t.attitude_rmse_rad);
  out << line;
  for (const std::string& w : result.warnings) out << "warning: " << w << "\n";
  out << result.message << "\n";
}

bool WriteTextFile(const std::string& path, const std::string& text, const char* command) {
  const std::optional<std::string> error = WriteFileAtomically(path, text);
  if (error && command != nullptr) std::cerr << command << ": cannot write " << *error << "\n";
  return !error;
}

sim::SimulationContext TerminalProgressContext() {
  sim::SimulationContext context;
  if (isatty(STDERR_FILENO) != 0) {
    context.on_progress = [](double simulated, double total) {
      std::fprintf(stderr, "\r[sim %.1f/%.1f s]", simulated, total);
      if (simulated + 1.0 > total) std::fprintf(stderr, "\n");
    };
  }
  return context;
}

}  // namespace uamp::cli
