#pragma once
// Plots through gnuplot (Debian's gnuplot-nox): write the data files, then
// a script, then run it in the output folder.  A missing gnuplot is not an
// error: plots are skipped with a warning.
#include <filesystem>
#include <string>

namespace bionicwear {

/// Path of the gnuplot executable ($BIONICWEAR_GNUPLOT or /usr/bin/gnuplot);
/// empty if absent.
std::string gnuplot_executable();

/// Runs gnuplot on the script file dir/name (already written) with `dir` as
/// working folder.  Returns false (and sets *warning) when gnuplot is
/// missing or fails.
bool run_gnuplot_file(const std::filesystem::path& dir, const std::string& name, std::string* warning = nullptr);

/// Writes `script` to dir/name (atomically), then run_gnuplot_file().
bool run_gnuplot_script(const std::filesystem::path& dir, const std::string& name, const std::string& script,
                        std::string* warning = nullptr);

}  // namespace bionicwear
