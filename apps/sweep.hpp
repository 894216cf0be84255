#pragma once
// `rclrc sweep GRID.yaml --out DIR`: study variants as independent `rclrc reproduce` processes on all cores,
// gathered into DIR/sweep.csv, DIR/sweep.json and DIR/sweep.png.
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace rclrc_cli {

struct SweepArgs {
  std::string grid, out;
  int jobs = 0;  ///< 0: the number of cores
  bool emit_jobs = false;
  bool collect = false;  ///< tables from runs made elsewhere (--emit-jobs on a cluster)
};

struct SweepCommand {
  CLI::App* sweep = nullptr;
  SweepArgs args;
};

/// The grid file, validated: `args` for every run, `vary` as (option, values) in file order.
struct SweepGrid {
  std::vector<std::string> args;
  std::vector<std::pair<std::string, std::vector<std::string>>> vary;
  bool plots = false;  ///< `--plots` in args: the runs draw their figures (it is not passed on)
};

/// One run of the cross product: its directory name and the varied values (one per vary key).
struct SweepRun {
  std::string name;
  std::vector<std::string> values;
};

/// Reads and validates GRID.yaml; throws std::runtime_error naming the file, the field and the reason.
SweepGrid loadSweepGrid(const std::string& path);
/// The cross product, keys in file order, the last key fastest; throws if two runs get the same name.
std::vector<SweepRun> sweepRuns(const SweepGrid& grid, const std::string& path);

/// Registers the subcommand on app; `cmd` must outlive parsing.
void addSweepCommand(CLI::App& app, SweepCommand& cmd);
/// `argv0` is the fallback for this executable's path when /proc/self/exe is not readable.
int runSweep(const SweepArgs& args, const std::string& argv0);

}  // namespace rclrc_cli
