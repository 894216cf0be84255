// `rclrc sweep` (sweep.hpp): grid file, the runs as child processes, the tables and the figure.
#include "sweep.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "plotter.hpp"
#include "run_process.hpp"

extern char** environ;

namespace fs = std::filesystem;

namespace rclrc_cli {

namespace {

std::string kindOf(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null: return "null";
    case YAML::NodeType::Scalar: return "a scalar";
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Map: return "a map";
    default: return "nothing";
  }
}

// Grid errors read "GRID.yaml:LINE: FIELD: REASON" so that the user finds the place at once.
[[noreturn]] void gridError(const std::string& path, const YAML::Node& at, const std::string& field,
                            const std::string& reason) {
  std::string line;
  if (at.IsDefined() && at.Mark().line >= 0) line = ":" + std::to_string(at.Mark().line + 1);
  throw std::runtime_error(path + line + ": " + field + ": " + reason);
}

// A value of args or vary: a string or a number, passed to reproduce as written in the file.
std::string scalarText(const std::string& path, const YAML::Node& n, const std::string& field) {
  if (!n.IsScalar())
    gridError(path, n, field, "expected a scalar (string or number), got " + kindOf(n));
  return n.Scalar();
}

// "--seed" and "--seed=3" both set the option --seed.
bool setsOption(const std::string& arg, const std::string& option) {
  return arg == option || arg.rfind(option + "=", 0) == 0;
}

// Directory names stay portable and need no quoting in a shell.
std::string sanitize(const std::string& s) {
  std::string o = s;
  for (char& c : o)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '=' || c == '-')) c = '-';
  return o;
}

std::string optionName(const std::string& option) { return option.substr(option.find_first_not_of('-')); }

std::string shellQuote(const std::string& s) {
  const bool plain = !s.empty() && s.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
                                                       "0123456789._=/,:+@%-") == std::string::npos;
  if (plain) return s;
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string csvCell(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string jsonText(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      o += '\\';
      o += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      o += buf;
    } else {
      o += c;
    }
  }
  return o + "\"";
}

// Shortest text that reads back as the same double: the tables hold exactly the summary's values.
std::string shortest(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// Readers of DIR see an old table or the new one, never a part (a sweep may be rerun into the same DIR).
void replaceFile(const fs::path& path, const std::string& content) {
  const fs::path tmp = path.string() + ".tmp" + std::to_string(::getpid());
  std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
  f << content;
  f.close();
  std::error_code ec;
  if (!f) ec = std::make_error_code(std::errc::io_error);
  else fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp);
    throw std::runtime_error(path.string() + ": cannot write: " + ec.message());
  }
}

std::optional<std::string> readWhole(const fs::path& path) {
  std::ifstream f(path);
  if (!f) return std::nullopt;
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// The metrics of one controller taken from summary.json, in table order.
struct Metric {
  const char* field;
  const char* at;  ///< key inside field, or nullptr for a plain number
};
constexpr Metric kMetrics[] = {{"link_error_rel", "30"}, {"link_error_rel", "100"}, {"link_error_rel", "150"},
                               {"fric_error_rel", "30"}, {"fric_error_rel", "100"}, {"fric_error_rel", "150"},
                               {"task2_rms_error", nullptr}, {"identity_residual_max", nullptr}};
constexpr std::size_t kNumMetrics = sizeof kMetrics / sizeof kMetrics[0];

using Values = std::vector<std::optional<double>>;  ///< one per kMetrics entry; empty = null or missing

struct RunResult {
  std::optional<int> exit_status;  ///< none with --collect: the runs were started elsewhere
  std::string status;  ///< "ok" or why the row has no numbers
  std::vector<std::pair<std::string, Values>> controllers;
  bool ok() const { return status == "ok"; }
};

// A number as a finite double; null, missing, "nan", strings and non-finite values are absent.
std::optional<double> finiteNumber(const YAML::Node& n) {
  if (!n.IsDefined() || !n.IsScalar()) return std::nullopt;
  const std::string& s = n.Scalar();
  double v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

// summary.json read with yaml-cpp (JSON is YAML 1.2 flow style); values that are null, missing or not finite
// become empty cells, a summary that is missing or not the expected shape makes the row a failure.
void readSummary(const fs::path& path, RunResult& r) {
  const std::optional<std::string> text = readWhole(path);
  if (!text) {
    r.status = "no summary.json";
    return;
  }
  try {
    const YAML::Node root = YAML::Load(*text);
    // IsDefined first: yaml-cpp throws on the type of a key that is not there.
    const YAML::Node ctrls = root.IsMap() ? root["controllers"] : YAML::Node();
    if (!ctrls.IsDefined() || !ctrls.IsMap()) {
      r.status = "summary.json has no controllers map";
      return;
    }
    for (const auto& kv : ctrls) {
      Values v(kNumMetrics);
      if (kv.second.IsMap())
        for (std::size_t i = 0; i < kNumMetrics; ++i) {
          const YAML::Node field = kv.second[kMetrics[i].field];
          if (!kMetrics[i].at) v[i] = finiteNumber(field);
          else if (field.IsDefined() && field.IsMap()) v[i] = finiteNumber(field[kMetrics[i].at]);
        }
      r.controllers.emplace_back(kv.first.as<std::string>(), std::move(v));
    }
    r.status = "ok";
  } catch (const YAML::Exception& e) {  // not JSON, or a shape that yaml-cpp cannot convert
    r.controllers.clear();
    r.status = "summary.json unreadable: " + e.msg;
  }
}

std::string selfExecutable(const std::string& argv0) {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) return self.string();
  if (argv0.find('/') != std::string::npos) return fs::absolute(argv0).string();
  // Started through PATH: the first executable of that name, as the shell found it.
  std::stringstream path(std::getenv("PATH") ? std::getenv("PATH") : "");
  for (std::string d; std::getline(path, d, ':');)
    if (!d.empty() && ::access((d + "/" + argv0).c_str(), X_OK) == 0) return fs::absolute(d + "/" + argv0).string();
  throw std::runtime_error("sweep: cannot find this executable (" + argv0 + ") to start the runs");
}

std::vector<std::string> childArgv(const std::string& exe, const SweepGrid& grid, const SweepRun& run,
                                   const std::string& out) {
  std::vector<std::string> a = {exe, "reproduce"};
  a.insert(a.end(), grid.args.begin(), grid.args.end());
  for (std::size_t i = 0; i < grid.vary.size(); ++i) {
    a.push_back(grid.vary[i].first);
    a.push_back(run.values[i]);
  }
  a.push_back("--out");
  a.push_back((fs::path(out) / run.name).string());
  bool no_plots = false;
  for (const std::string& s : grid.args) no_plots = no_plots || s == "--no-plots";
  if (!grid.plots && !no_plots) a.push_back("--no-plots");
  return a;
}

// Starts argv without a shell, stdin from /dev/null, stdout and stderr into log. Returns the pid, or -1 with
// the reason in `error`.
pid_t spawnLogged(const std::vector<std::string>& argv, const std::string& log, std::string& error) {
  std::vector<char*> args;
  for (const std::string& s : argv) args.push_back(const_cast<char*>(s.c_str()));  // execv's signature only
  args.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = -1;
  // glibc reports a failed open or exec in the child as posix_spawn's return value.
  const int err = posix_spawn(&pid, argv[0].c_str(), &fa, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (err != 0) {
    error = std::strerror(err);
    return -1;
  }
  return pid;
}

// Runs every command, at most `jobs` at once, and returns each one's exit status (128 + signal for a
// signal, 127 when it could not be started) and status text. One run's failure does not stop the others.
std::vector<RunResult> runAll(const std::vector<std::vector<std::string>>& cmds, const std::vector<fs::path>& dirs,
                              int jobs) {
  using Clock = std::chrono::steady_clock;
  std::vector<RunResult> res(cmds.size());
  std::map<pid_t, std::pair<std::size_t, Clock::time_point>> running;
  std::size_t next = 0, done = 0;
  const auto report = [&](std::size_t i, double s) {
    ++done;
    std::printf("[%zu/%zu] %s: %s", done, cmds.size(), dirs[i].filename().c_str(), res[i].status.c_str());
    if (s >= 0) std::printf(" (%.1f s)", s);
    if (res[i].status != "ok") std::printf(", see %s", (dirs[i] / "run.log").c_str());
    std::printf("\n");
    std::fflush(stdout);
  };
  while (done < cmds.size()) {
    while (running.size() < static_cast<std::size_t>(jobs) && next < cmds.size()) {
      const std::size_t i = next++;
      std::string error;
      std::error_code ec;
      fs::create_directories(dirs[i], ec);
      fs::remove(dirs[i] / "summary.json", ec);  // a stale summary from an earlier sweep must not count
      const pid_t pid = spawnLogged(cmds[i], (dirs[i] / "run.log").string(), error);
      if (pid < 0) {
        res[i].exit_status = 127;
        res[i].status = "cannot start: " + error;
        report(i, -1);
      } else {
        running[pid] = {i, Clock::now()};
      }
    }
    if (running.empty()) continue;
    int st = 0;
    const pid_t pid = ::waitpid(-1, &st, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(std::string("sweep: waitpid: ") + std::strerror(errno));
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;  // not one of the runs
    const auto [i, t0] = it->second;
    running.erase(it);
    RunResult& r = res[i];
    if (WIFEXITED(st)) {
      r.exit_status = WEXITSTATUS(st);
      r.status = *r.exit_status == 0 ? "ok" : "exit " + std::to_string(*r.exit_status);
    } else {
      r.exit_status = 128 + WTERMSIG(st);
      r.status = "signal " + std::to_string(WTERMSIG(st));
    }
    if (*r.exit_status == 0) readSummary(dirs[i] / "summary.json", r);
    report(i, std::chrono::duration<double>(Clock::now() - t0).count());
  }
  return res;
}

// Controllers in order of first appearance over the runs.
std::vector<std::string> controllerNames(const std::vector<RunResult>& res) {
  std::vector<std::string> names;
  for (const RunResult& r : res)
    for (const auto& c : r.controllers)
      if (std::find(names.begin(), names.end(), c.first) == names.end()) names.push_back(c.first);
  return names;
}

const Values* valuesOf(const RunResult& r, const std::string& name) {
  for (const auto& c : r.controllers)
    if (c.first == name) return &c.second;
  return nullptr;
}

std::string csvTable(const SweepGrid& g, const std::vector<SweepRun>& runs, const std::vector<RunResult>& res) {
  const std::vector<std::string> names = controllerNames(res);
  std::string s = "run";
  const auto cell = [&s](const std::string& text) {  // appends in place: GCC 12 warns on literal + string&&
    s += ',';
    s += csvCell(text);
  };
  for (const auto& kv : g.vary) cell(optionName(kv.first));
  s += ",exit_status,status";
  for (const std::string& c : names)
    for (const Metric& m : kMetrics) cell(c + "." + m.field + (m.at ? std::string(".") + m.at : ""));
  s += "\n";
  for (std::size_t k = 0; k < runs.size(); ++k) {
    s += csvCell(runs[k].name);
    for (const std::string& v : runs[k].values) cell(v);
    cell(res[k].exit_status ? std::to_string(*res[k].exit_status) : "");
    cell(res[k].status);
    for (const std::string& c : names) {
      const Values* v = valuesOf(res[k], c);
      for (std::size_t i = 0; i < kNumMetrics; ++i) cell(v && (*v)[i] ? shortest(*(*v)[i]) : "");
    }
    s += "\n";
  }
  return s;
}

std::string jsonTable(const std::string& grid_path, const SweepGrid& g, const std::vector<SweepRun>& runs,
                      const std::vector<RunResult>& res) {
  const std::vector<std::string> names = controllerNames(res);
  const auto num = [](const std::optional<double>& v) { return v ? shortest(*v) : std::string("null"); };
  std::string s = "{\"grid\": " + jsonText(grid_path) + ", \"vary\": [";
  for (std::size_t i = 0; i < g.vary.size(); ++i) s += (i ? ", " : "") + jsonText(g.vary[i].first);
  s += "], \"controllers\": [";
  for (std::size_t i = 0; i < names.size(); ++i) s += (i ? ", " : "") + jsonText(names[i]);
  s += "],\n \"runs\": [";
  for (std::size_t k = 0; k < runs.size(); ++k) {
    s += std::string(k ? "," : "") + "\n  {\"run\": " + jsonText(runs[k].name) + ", \"options\": {";
    for (std::size_t i = 0; i < g.vary.size(); ++i)
      s += (i ? ", " : "") + jsonText(g.vary[i].first) + ": " + jsonText(runs[k].values[i]);
    s += "}, \"exit_status\": " + (res[k].exit_status ? std::to_string(*res[k].exit_status) : "null") +
         ", \"status\": " + jsonText(res[k].status) +
         ", \"ok\": " + (res[k].ok() ? "true" : "false") + ",\n   \"controllers\": {";
    for (std::size_t c = 0; c < res[k].controllers.size(); ++c) {
      const Values& v = res[k].controllers[c].second;
      s += (c ? ", " : "") + jsonText(res[k].controllers[c].first) + ": {";
      std::string open;  // the field whose {"30": ...} object is open
      for (std::size_t i = 0; i < kNumMetrics; ++i) {
        const Metric& m = kMetrics[i];
        if (!open.empty() && (!m.at || open != m.field)) s += "}", open.clear();
        const std::string sep = i == 0 ? "" : ", ";
        if (!m.at) {
          s += sep + jsonText(m.field) + ": " + num(v[i]);
        } else if (open.empty()) {
          s += sep + jsonText(m.field) + ": {" + jsonText(m.at) + ": " + num(v[i]);
          open = m.field;
        } else {
          s += sep + jsonText(m.at) + ": " + num(v[i]);
        }
      }
      if (!open.empty()) s += "}";
      s += "}";
    }
    s += "}}";
  }
  s += "\n]}\n";
  return s;
}

}  // namespace

SweepGrid loadSweepGrid(const std::string& path) {
  const std::optional<std::string> text = readWhole(path);
  if (!text) throw std::runtime_error(path + ": cannot read the grid file");
  YAML::Node loaded;
  try {
    loaded = YAML::Load(*text);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(path + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
  }
  const YAML::Node root = loaded;  // const: lookups must not add keys
  if (!root.IsMap()) gridError(path, root, "grid", "expected a map with args and vary, got " + kindOf(root));
  std::set<std::string> keys;
  for (const auto& kv : root) {
    const std::string k = scalarText(path, kv.first, "grid key");
    if (!keys.insert(k).second) gridError(path, kv.first, k, "duplicate key");
    if (k != "args" && k != "vary") gridError(path, kv.first, k, "unknown key (expected args and vary)");
  }
  SweepGrid g;
  if (const YAML::Node args = root["args"]; args.IsDefined()) {
    if (!args.IsSequence()) gridError(path, args, "args", "expected a list of strings, got " + kindOf(args));
    for (std::size_t i = 0; i < args.size(); ++i) {
      const std::string field = "args[" + std::to_string(i) + "]";
      const std::string a = scalarText(path, args[i], field);
      if (setsOption(a, "--out")) gridError(path, args[i], field, "--out is set by the sweep (DIR/<run>)");
      if (a == "--plots") g.plots = true;  // the sweep's own switch: reproduce draws its figures by default
      else g.args.push_back(a);
    }
  }
  const YAML::Node vary = root["vary"];
  if (!vary.IsDefined()) gridError(path, root, "vary", "missing (a map from option to a list of values)");
  if (!vary.IsMap() || vary.size() == 0)
    gridError(path, vary, "vary", "expected a non-empty map from option to a list of values, got " +
                                      (vary.IsMap() ? std::string("an empty map") : kindOf(vary)));
  std::set<std::string> options;
  for (const auto& kv : vary) {
    const std::string opt = scalarText(path, kv.first, "vary key");
    const std::string field = "vary." + opt;
    if (!options.insert(opt).second) gridError(path, kv.first, field, "duplicate option");
    if (opt.size() < 3 || opt.rfind("--", 0) != 0 || opt.find('=') != std::string::npos)
      gridError(path, kv.first, field, "expected an option name like --seed");
    if (opt == "--out") gridError(path, kv.first, field, "--out is set by the sweep (DIR/<run>)");
    if (opt == "--plots" || opt == "--no-plots") gridError(path, kv.first, field, "a switch, not an option to vary");
    for (const std::string& a : g.args)
      if (setsOption(a, opt)) gridError(path, kv.first, field, "also given in args (" + a + ")");
    if (!kv.second.IsSequence())
      gridError(path, kv.second, field, "expected a list of values, got " + kindOf(kv.second));
    if (kv.second.size() == 0) gridError(path, kv.second, field, "empty list (no run would be made)");
    std::vector<std::string> values;
    for (std::size_t i = 0; i < kv.second.size(); ++i)
      values.push_back(scalarText(path, kv.second[i], field + "[" + std::to_string(i) + "]"));
    g.vary.emplace_back(opt, std::move(values));
  }
  return g;
}

std::vector<SweepRun> sweepRuns(const SweepGrid& g, const std::string& path) {
  std::size_t total = 1;
  for (const auto& kv : g.vary) total *= kv.second.size();
  std::vector<SweepRun> runs;
  std::map<std::string, std::size_t> seen;
  std::vector<std::size_t> idx(g.vary.size(), 0);  // an odometer: the last key turns fastest
  for (std::size_t r = 0; r < total; ++r) {
    SweepRun run;
    for (std::size_t i = 0; i < g.vary.size(); ++i) {
      run.values.push_back(g.vary[i].second[idx[i]]);
      if (i) run.name += '_';
      run.name += sanitize(optionName(g.vary[i].first)) + "=" + sanitize(run.values.back());
    }
    if (!seen.emplace(run.name, r).second)
      throw std::runtime_error(path + ": vary: two runs get the directory name " + run.name +
                               " (values that differ only in characters outside [A-Za-z0-9.=-])");
    runs.push_back(std::move(run));
    for (std::size_t i = g.vary.size(); i-- > 0;) {
      if (++idx[i] < g.vary[i].second.size()) break;
      idx[i] = 0;
    }
  }
  return runs;
}

void addSweepCommand(CLI::App& app, SweepCommand& cmd) {
  SweepArgs& a = cmd.args;
  cmd.sweep = app.add_subcommand("sweep", "Run study variants (a grid of reproduce options) as parallel processes");
  cmd.sweep->add_option("grid", a.grid, "GRID.yaml: args (for every run) and vary (option: [values], cross product)")
      ->required();
  cmd.sweep->add_option("--out", a.out, "output directory: DIR/<run>/, DIR/sweep.csv, sweep.json, sweep.png")
      ->required();
  cmd.sweep->add_option("--jobs", a.jobs, "runs at once (default: the number of cores)")->check(CLI::PositiveNumber);
  auto* emit =
      cmd.sweep->add_flag("--emit-jobs", a.emit_jobs, "print one shell-quoted command line per run and run nothing");
  cmd.sweep->add_flag("--collect", a.collect, "run nothing: tables and figure from DIR/<run>/summary.json (after --emit-jobs)")
      ->excludes(emit);
}

int runSweep(const SweepArgs& a, const std::string& argv0) {
  const SweepGrid grid = loadSweepGrid(a.grid);
  const std::vector<SweepRun> runs = sweepRuns(grid, a.grid);
  const std::string exe = selfExecutable(argv0);
  std::vector<std::vector<std::string>> cmds;
  std::vector<fs::path> dirs;
  for (const SweepRun& r : runs) {
    cmds.push_back(childArgv(exe, grid, r, a.out));
    dirs.push_back(fs::path(a.out) / r.name);
  }
  if (a.emit_jobs) {
    for (const auto& c : cmds) {
      std::string line;
      for (const std::string& s : c) line += (line.empty() ? "" : " ") + shellQuote(s);
      std::printf("%s\n", line.c_str());
    }
    return 0;
  }
  const int jobs = a.jobs > 0 ? a.jobs : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  fs::create_directories(a.out);
  if (a.collect) std::printf("rclrc sweep: collecting %zu runs from %s/\n", runs.size(), a.out.c_str());
  else std::printf("rclrc sweep: %zu runs of %s, %d at once, into %s/\n", runs.size(), exe.c_str(), jobs, a.out.c_str());
  std::fflush(stdout);
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<RunResult> res(runs.size());
  if (a.collect) {
    for (std::size_t i = 0; i < runs.size(); ++i) readSummary(dirs[i] / "summary.json", res[i]);
  } else {
    res = runAll(cmds, dirs, jobs);
  }
  replaceFile(fs::path(a.out) / "sweep.csv", csvTable(grid, runs, res));
  replaceFile(fs::path(a.out) / "sweep.json", jsonTable(a.grid, grid, runs, res));
  std::size_t failed = 0;
  for (const RunResult& r : res) failed += r.ok() ? 0 : 1;
  std::printf("%zu of %zu runs ok in %.1f s wall; wrote %s/sweep.csv and %s/sweep.json\n", runs.size() - failed,
              runs.size(), std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
              a.out.c_str(), a.out.c_str());
  bool plotted = false;
  const std::string script = findScript("plot_sweep.py");
  if (script.empty()) {
    std::printf("plot script plot_sweep.py not found: sweep.png skipped\n");
  } else {
    try {
      const int st = runProcess({"/usr/bin/python3", script, a.out});
      plotted = st == 0;
      if (!plotted)
        std::printf("plotting failed (exit status %d; needs /usr/bin/python3 with matplotlib): sweep.png not made\n", st);
    } catch (const std::exception& e) {
      std::printf("plotting failed: %s\n", e.what());
    }
  }
  if (plotted) std::printf("figure: %s/sweep.png\n", a.out.c_str());
  if (failed > 0) return 2;
  return plotted ? 0 : 3;
}

}  // namespace rclrc_cli
