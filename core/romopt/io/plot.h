#pragma once
// Plots are drawn by small matplotlib scripts (scripts/plots/*.py) run with Debian's
// /usr/bin/python3 (the python3 first on PATH may lack matplotlib). A missing interpreter or
// matplotlib is a warning, never a failed study: the data files are the result, plots a view.
#include <string>
#include <vector>

namespace romopt::io {

/// The folder holding the plot scripts (installed share/romopt/plots, or the source tree's
/// scripts/plots when run from the build tree). ROMOPT_PLOT_DIR overrides.
std::string plot_script_dir();

/// Runs `<plot_script_dir>/<script>` with `args`. Returns true if it exited 0; otherwise prints
/// a warning to stderr naming the script and returns false.
bool run_plot(const std::string& script, const std::vector<std::string>& args);

}  // namespace romopt::io
