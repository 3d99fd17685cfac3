#pragma once

// The one-screen summary of a simulation that `uamp simulate` and `uamp plan-and-simulate` print, and the
// writing of the simulation's files.

#include <ostream>
#include <string>

#include "uamp/sim/simulate.h"

namespace uamp::cli {

/// One line per step (index, action, success, position / attitude RMSE and max, arm RMSE, largest contact
/// force), then the totals and the message.
void PrintSimulationSummary(const sim::SimulationResult& result, std::ostream& out);

/// Writes `text` to `path`, never half (WriteFileAtomically, output_file.h); false when the file
/// cannot be written, after printing "<command>: cannot write <path>: <reason>" on stderr when
/// `command` is given.
bool WriteTextFile(const std::string& path, const std::string& text, const char* command = nullptr);

/// Progress on stderr when it is a terminal ("\r[sim 12.0/40.5 s]"), nothing otherwise.
sim::SimulationContext TerminalProgressContext();

}  // namespace uamp::cli
