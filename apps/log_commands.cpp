// `rclrc identify` and `rclrc replay` (log_commands.hpp).
#include "log_commands.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "rclrc/control/config.hpp"
#include "rclrc/identification/replay.hpp"
#include "rclrc/identification/smoothing.hpp"
#include "plotter.hpp"
#include "run_process.hpp"

namespace rclrc_cli {

namespace {

using rclrc::MatrixX;
using rclrc::VectorX;

void parseRange(const std::string& text, const char* option, double out[2]) {
  const std::size_t colon = text.find(':');
  try {
    if (colon == std::string::npos) throw std::invalid_argument("");
    std::size_t p1 = 0, p2 = 0;
    const std::string a = text.substr(0, colon), b = text.substr(colon + 1);
    out[0] = std::stod(a, &p1);
    out[1] = std::stod(b, &p2);
    if (p1 != a.size() || p2 != b.size()) throw std::invalid_argument("");
  } catch (const std::exception&) {
    throw std::invalid_argument(std::string(option) + ": expected a:b (fractions of the log after the skip), got '" +
                                text + "'");
  }
}

// Numbers for JSON: non-finite values are null (JSON has no NaN).
std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}
std::string numList(const VectorX& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + num(v[i]);
  return s + "]";
}
std::string jsonString(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\', o += c;
    else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      o += buf;
    } else o += c;
  }
  return o + "\"";
}

// Writes the whole file under a temporary name in the same directory, then renames it over `path`: readers
// see the old file or the new one, never a part.
void writeAtomically(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".tmp" + std::to_string(::getpid());
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw std::runtime_error(tmp + ": cannot write");
    f << content;
    f.flush();
    if (!f) {
      std::filesystem::remove(tmp);
      throw std::runtime_error(tmp + ": write failed");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp);
    throw std::runtime_error(path + ": cannot rename from " + tmp + ": " + ec.message());
  }
}

// Draws the figure: returns false (with a message) on failure.
bool plot(Plotter& p, const std::string& script_name, const std::string& figure) {
  if (p.script.empty()) {
    std::printf("plot script %s not found: %s skipped\n", script_name.c_str(), figure.c_str());
    return false;
  }
  if (!p.child) {
    std::printf("plotting failed: %s\n", p.error.c_str());
    return false;
  }
  std::fflush(stdout);
  int st = -1;
  try {
    st = p.child->release();
  } catch (const std::exception& e) {
    std::printf("plotting failed: %s\n", e.what());
    return false;
  }
  if (st != 0) {
    std::printf("plotting failed (exit status %d; needs /usr/bin/python3 with matplotlib): %s not made\n", st,
                figure.c_str());
    return false;
  }
  std::printf("figure: %s\n", figure.c_str());
  return true;
}

struct Prepared {
  rclrc::BaseParameters bp;
  rclrc::JointLog log;
  rclrc::IdentificationOptions id;
  rclrc::LogSplit split;
  std::vector<rclrc::JointLog::Gap> gaps;
  VectorX prior;
};

Prepared prepare(const LogCommandArgs& a, const rclrc::Model& model) {
  Prepared p;
  p.id = a.id;
  parseRange(a.train, "--train", p.id.train);
  parseRange(a.validate, "--validate", p.id.validate);
  p.id.tau_hold = rclrc::torqueHoldFromString(a.tau_hold);
  p.id.check();
  p.log = rclrc::loadJointLog(a.log, model.dof());
  p.split = rclrc::splitLog(p.log, p.id);
  p.gaps = p.log.gaps(p.id.max_gap);
  if (a.qd_noise == "auto") {
    p.id.qd_noise = rclrc::estimateQdNoise(p.log);
  } else if (!a.qd_noise.empty()) {
    std::size_t used = 0;
    double s = std::numeric_limits<double>::quiet_NaN();
    try {
      s = std::stod(a.qd_noise, &used);
    } catch (const std::exception&) {
    }
    if (used != a.qd_noise.size() || !std::isfinite(s) || s < 0.0 || s > 1e3)
      throw std::invalid_argument("--qd-noise: expected auto or a number in [0, 1e3] [rad/s], got '" + a.qd_noise + "'");
    p.id.qd_noise = VectorX::Constant(model.dof(), s);
  }
  p.bp = rclrc::computeBaseParameters(model);
  p.prior.resize(p.bp.m + 3 * model.dof());
  p.prior << p.bp.P_p * model.linkParameters(), model.frictionParameters();
  std::printf("log %s: %d samples of %d joints, %.3f s, median step %.3g ms; %zu gaps > %.3g ms",
              p.log.source.c_str(), p.log.samples(), p.log.dof(), p.log.duration(), 1e3 * p.log.medianStep(),
              p.gaps.size(), 1e3 * p.id.max_gap);
  for (std::size_t i = 0; i < p.gaps.size() && i < 8; ++i)
    std::printf("%s %.3f s (%.2f ms)", i ? "," : ":", p.gaps[i].t, 1e3 * p.gaps[i].step);
  std::printf("%s\ntrain [%.3f, %.3f) s, validate [%.3f, %.3f) s; torque hold %s\n", p.gaps.size() > 8 ? ", ..." : "",
              p.split.train.begin, p.split.train.end, p.split.validate.begin, p.split.validate.end,
              rclrc::toString(p.id.tau_hold));
  return p;
}

std::string splitJson(const Prepared& p) {
  std::ostringstream s;
  s << "\"train_s\": [" << num(p.split.train.begin) << ", " << num(std::min(p.split.train.end, p.log.t[p.log.samples() - 1]))
    << "], \"validate_s\": [" << num(p.split.validate.begin) << ", "
    << num(std::min(p.split.validate.end, p.log.t[p.log.samples() - 1])) << "]";
  return s.str();
}

std::string gapsJson(const Prepared& p) {
  std::string s = "[";
  for (std::size_t i = 0; i < p.gaps.size(); ++i)
    s += (i ? ", " : "") + std::string("{\"t\": ") + num(p.gaps[i].t) + ", \"step\": " + num(p.gaps[i].step) + "}";
  return s + "]";
}

void makeDirectory(const std::string& out) {
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec || !std::filesystem::is_directory(out)) throw std::runtime_error(out + ": cannot create the output directory");
}

rclrc::Model withSmoothing(const rclrc::Model& loaded, double eps) {
  rclrc::Model m = loaded;
  if (eps >= 0.0) m.friction.smoothing.setConstant(eps);
  return m;
}

}  // namespace

void addLogCommands(CLI::App& app, LogCommands& c) {
  LogCommandArgs& a = c.args;
  auto common = [&a](CLI::App* s) {
    s->add_option("LOG", a.log, "CSV log: t, q1..qn, qd1..qn, tau1..taun (docs/identification.md)")->required();
    s->add_option("--robot", a.robot, "panda, ur5e, iiwa14, gen3, FILE.yaml or FILE.urdf")->capture_default_str();
    s->add_option("--out", a.out, "output directory")->capture_default_str();
    s->add_option("--skip", a.id.skip, "start-up left out of both ranges [s]")->capture_default_str();
    s->add_option("--train", a.train, "training range a:b, fractions of the log after the skip")->capture_default_str();
    s->add_option("--validate", a.validate, "validation range c:d, fractions of the log after the skip")
        ->capture_default_str();
    s->add_option("--tau-hold", a.tau_hold,
                  "torque between samples: trapezoid (sampled measured torque) or previous (zero-order hold of a "
                  "commanded torque, e.g. rclrc reproduce's logs)")
        ->capture_default_str();
    s->add_option("--max-gap", a.id.max_gap, "report steps longer than this [s]")->capture_default_str();
    s->add_option("--smooth-window", a.id.smooth_window, "Savitzky-Golay window of scoring and idim [samples at 1 kHz]")
        ->capture_default_str();
    s->add_option("--coulomb-smoothing", a.coulomb_smoothing,
                  "Coulomb shape of the regressor: tanh(qd/EPS), 0 = sign (default: the robot file's)")
        ->check(CLI::NonNegativeNumber);
    s->add_flag("--no-plots", a.no_plots, "skip the matplotlib figure");
  };
  c.identify = app.add_subcommand("identify", "Batch identification from a log (af, ddf, idim) scored on a held-out range");
  common(c.identify);
  c.identify->add_option("--method", a.methods, "comma-separated: af, ddf, idim")->capture_default_str();
  c.identify->add_option("--alpha", a.alpha, "filter bandwidth of af and ddf [rad/s]")->capture_default_str();
  c.identify->add_option("--lambda-d", a.id.lambda_d, "DDF bandwidth of ddf [rad/s]")->capture_default_str();
  c.identify->add_option("--filter-order", a.id.filter_order, "af/ddf learning filter: 1 (L) or 2 (L^2)")
      ->capture_default_str();
  c.identify->add_option("--ridge", a.id.ridge, "ridge weight toward the model file's parameters (relative to tr(Theta)/N)")
      ->capture_default_str();
  c.identify->add_option("--idim-decimation", a.id.idim_decimation, "idim keeps every N-th 1 kHz sample")
      ->capture_default_str();
  c.identify->add_option("--qd-noise", a.qd_noise,
                         "af/ddf: compensate Theta for white qd noise of this std dev [rad/s], or 'auto' (estimated "
                         "from the log's second differences)");
  c.replay = app.add_subcommand("replay", "Run a controller's online learner open loop over a log");
  common(c.replay);
  c.replay->add_option("--controller", a.controller, "rclrc or clrc (any adaptive kind)")->capture_default_str();
  c.replay->add_option("--config", a.config, "controller YAML (over the paper's defaults)");
  c.replay->add_option("--alpha", a.alpha, "filter bandwidth (default: the controller's, 10)")
      ->each([&a](const std::string&) { a.alpha_set = true; });
  c.replay->add_option("--csv-decimation", a.csv_decimation, "one replay.csv row every N periods")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
}

int runIdentify(const LogCommandArgs& a, const rclrc::Model& loaded) {
  const rclrc::Model model = withSmoothing(loaded, a.coulomb_smoothing);
  std::vector<rclrc::IdentificationMethod> methods;
  {
    std::stringstream ss(a.methods);
    for (std::string m; std::getline(ss, m, ',');) {
      const auto k = rclrc::identificationMethodFromString(m);
      for (auto o : methods)
        if (o == k) throw std::invalid_argument("--method: '" + m + "' given twice");
      methods.push_back(k);
    }
    if (methods.empty()) throw std::invalid_argument("--method: give at least one of af, ddf, idim");
  }
  Plotter plotter = a.no_plots ? Plotter{} : startPlotter("plot_identify.py", a.out);
  LogCommandArgs args = a;
  args.id.alpha = a.alpha;
  Prepared p = prepare(args, model);
  makeDirectory(a.out);
  const rclrc::UniformLog smoothed = rclrc::smoothJointLog(p.log, p.id.grid_dt, p.id.smooth_window, p.id.smooth_order);
  const rclrc::TorqueScorer scorer(model, p.bp, smoothed, p.split.validate);
  const int n = model.dof(), N = p.bp.m + 3 * n;

  struct Row {
    std::string name;
    rclrc::IdentificationResult r;
    rclrc::TorqueScorer::Score s;
  };
  std::vector<Row> rows;
  for (auto m : methods) {
    Row row{rclrc::toString(m), rclrc::identify(model, p.bp, p.log, m, p.id, p.prior), {}};
    row.s = scorer.score(row.r.W);
    rows.push_back(row);
  }
  const rclrc::TorqueScorer::Score prior = scorer.score(p.prior);

  std::printf("%-6s %8s %12s %12s %10s %8s  validation RMS per joint [N m]\n", "method", "alpha", "val rel RMS",
              "lambda_min", "cond", "wall s");
  for (const Row& r : rows) {
    std::printf("%-6s %8s %12.4g %12.4g %10.3g %8.3f ", r.name.c_str(),
                r.r.method == rclrc::IdentificationMethod::Idim ? "-" : num(p.id.alpha).c_str(), r.s.rel_rms,
                r.r.lambda_min, r.r.condition, r.r.wall_s);
    for (int j = 0; j < n; ++j) std::printf(" %.3g", r.s.rms[j]);
    std::printf("\n");
  }
  std::printf("%-6s %8s %12.4g %12s %10s %8s ", "prior", "-", prior.rel_rms, "-", "-", "-");
  for (int j = 0; j < n; ++j) std::printf(" %.3g", prior.rms[j]);
  std::printf("\n");

  // identified.yaml: each base parameter by name, and friction, per method.
  std::ostringstream y;
  y << "# rclrc identify: base parameters W_base = P_p W_link (names give each regrouping) and friction\n"
    << "robot: " << jsonString(model.name) << "\nlog: " << jsonString(std::filesystem::path(p.log.source).filename().string())
    << "\nN: " << N << "\nmethods:\n";
  char buf[64];
  for (const Row& r : rows) {
    y << "  " << r.name << ":\n";
    if (r.r.method != rclrc::IdentificationMethod::Idim) y << "    alpha: " << num(p.id.alpha) << "\n";
    y << "    validation_rel_rms: " << num(r.s.rel_rms) << "\n    base_parameters:\n";
    for (int i = 0; i < p.bp.m; ++i) {
      std::snprintf(buf, sizeof buf, "%.17g", r.r.W[i]);
      y << "      - {name: " << jsonString(p.bp.names[static_cast<std::size_t>(i)]) << ", value: " << buf << "}\n";
    }
    y << "    friction:\n";
    const char* kinds[3] = {"viscous", "coulomb", "offset"};
    for (int c = 0; c < 3; ++c) {
      y << "      " << kinds[c] << ": [";
      for (int j = 0; j < n; ++j) {
        std::snprintf(buf, sizeof buf, "%.17g", r.r.W[p.bp.m + c * n + j]);
        y << (j ? ", " : "") << buf;
      }
      y << "]\n";
    }
  }
  writeAtomically(a.out + "/identified.yaml", y.str());

  std::ostringstream js;
  js << "{\"log\": " << jsonString(std::filesystem::path(p.log.source).filename().string())
     << ", \"robot\": " << jsonString(model.name) << ", \"samples\": " << p.log.samples() << ", \"N\": " << N << ",\n "
     << splitJson(p) << ", \"tau_hold\": \"" << rclrc::toString(p.id.tau_hold) << "\", \"ridge\": " << num(p.id.ridge)
     << ",\n \"qd_noise\": " << (p.id.qd_noise.size() ? numList(p.id.qd_noise) : std::string("null"))
     << ", \"qd_noise_estimate\": " << numList(rclrc::estimateQdNoise(p.log))  // for the config's qd_noise
     << ",\n \"scoring\": {\"grid_dt\": " << num(p.id.grid_dt) << ", \"savitzky_golay_window\": " << p.id.smooth_window
     << ", \"savitzky_golay_order\": " << p.id.smooth_order << "},\n \"gaps\": " << gapsJson(p) << ",\n \"methods\": {";
  for (const Row& r : rows)
    js << "\n  \"" << r.name << "\": {\"alpha\": "
       << (r.r.method == rclrc::IdentificationMethod::Idim ? std::string("null") : num(p.id.alpha))
       << ", \"validation_rel_rms\": " << num(r.s.rel_rms) << ", \"validation_rms\": " << numList(r.s.rms)
       << ",\n   \"train_lambda_min\": " << num(r.r.lambda_min) << ", \"train_condition\": " << num(r.r.condition)
       << ", \"train_samples\": " << r.r.samples << ", \"wall_s\": " << num(r.r.wall_s) << "},";
  js << "\n  \"prior\": {\"validation_rel_rms\": " << num(prior.rel_rms) << ", \"validation_rms\": " << numList(prior.rms)
     << "}}}\n";

  // validation.csv: the smoothed measured torque and each prediction on the validation grid (for the figure).
  std::ostringstream v;
  v << "t";
  for (int j = 1; j <= n; ++j) v << ",tau" << j;
  std::vector<MatrixX> preds;
  for (const Row& r : rows) {
    for (int j = 1; j <= n; ++j) v << "," << r.name << j;
    preds.push_back(scorer.predict(r.r.W));
  }
  for (int j = 1; j <= n; ++j) v << ",prior" << j;
  preds.push_back(scorer.predict(p.prior));
  v << "\n";
  for (Eigen::Index k = 0; k < scorer.time().size(); ++k) {
    std::snprintf(buf, sizeof buf, "%.6f", scorer.time()[k]);
    v << buf;
    for (int j = 0; j < n; ++j) {
      std::snprintf(buf, sizeof buf, ",%.6g", scorer.measured()(k, j));
      v << buf;
    }
    for (const MatrixX& P : preds)
      for (int j = 0; j < n; ++j) {
        std::snprintf(buf, sizeof buf, ",%.6g", P(k, j));
        v << buf;
      }
    v << "\n";
  }
  writeAtomically(a.out + "/validation.csv", v.str());
  writeAtomically(a.out + "/summary.json", js.str());
  std::printf("wrote %s/identified.yaml, %s/summary.json, %s/validation.csv\n", a.out.c_str(), a.out.c_str(),
              a.out.c_str());
  if (!a.no_plots && !plot(plotter, "plot_identify.py", a.out + "/torques.png")) return 3;
  return 0;
}

int runReplay(const LogCommandArgs& a, const rclrc::Model& loaded) {
  const rclrc::Model model = withSmoothing(loaded, a.coulomb_smoothing);
  Prepared p = prepare(a, model);
  const int n = model.dof(), N = p.bp.m + 3 * n;
  rclrc::ControllerConfig cfg = rclrc::ControllerConfig::paperDefaults(model, N);
  if (!a.config.empty()) cfg = rclrc::loadControllerConfig(a.config, model, N);
  cfg.kind = rclrc::controllerKindFromString(a.controller);
  if (a.alpha_set) cfg.alpha = a.alpha;
  if (cfg.kind == rclrc::ControllerKind::ComputedTorque || cfg.kind == rclrc::ControllerKind::Pd)
    throw std::invalid_argument("--controller: replay needs an adaptive controller (rclrc, clrc, slotine_li, carc)");
  cfg.validate(n, N);
  makeDirectory(a.out);
  const rclrc::UniformLog smoothed = rclrc::smoothJointLog(p.log, p.id.grid_dt, p.id.smooth_window, p.id.smooth_order);
  const rclrc::TorqueScorer scorer(model, p.bp, smoothed, p.split.validate);

  std::ostringstream csv;
  csv << "t";
  for (int i = 1; i <= N; ++i) csv << ",W" << i;
  csv << ",sigma_e";
  for (int j = 1; j <= n; ++j) csv << ",res" << j;
  csv << "\n";
  long count = 0;
  VectorX res(n);
  char buf[40];
  const rclrc::ReplayResult r = rclrc::replayLog(model, p.log, cfg, p.id, [&](double t, const rclrc::AdaptiveController& c) {
    if (count++ % a.csv_decimation) return;
    std::snprintf(buf, sizeof buf, "%.4f", t);
    csv << buf;
    for (int i = 0; i < N; ++i) {
      std::snprintf(buf, sizeof buf, ",%.9g", c.estimate()[i]);
      csv << buf;
    }
    std::snprintf(buf, sizeof buf, ",%.6g", c.memory().sigmaE());
    csv << buf;
    res = c.filteredTorque();
    res.noalias() -= c.filteredRegressor() * c.estimate();  // filtered prediction residual τ_f − Φ_f Ŵ
    for (int j = 0; j < n; ++j) {
      std::snprintf(buf, sizeof buf, ",%.6g", res[j]);
      csv << buf;
    }
    csv << "\n";
  });
  auto score = [&](const VectorX& W) { return W.size() ? scorer.score(W).rel_rms : std::numeric_limits<double>::quiet_NaN(); };
  rclrc::IdentificationOptions batch = p.id;
  batch.alpha = cfg.alpha;
  batch.filter_order = cfg.filter_order;  // the controller's own filter
  const rclrc::IdentificationResult af = rclrc::identify(model, p.bp, p.log, rclrc::IdentificationMethod::Af, batch);
  const double s5 = score(r.W_5), s10 = score(r.W_10), se = score(r.W_end), saf = scorer.score(af.W).rel_rms;
  std::printf("replay %s (alpha %g): validation relative RMS %s at +5 s, %s at +10 s, %s at the end (%.3f s); batch af "
              "at alpha %g: %.4g (end/batch = %.4f); %lld selections; %.2f s wall\n",
              rclrc::toString(cfg.kind), cfg.alpha, num(s5).c_str(), num(s10).c_str(), num(se).c_str(), r.t_end, cfg.alpha,
              saf, se / saf, static_cast<long long>(r.selections), r.wall_s);
  std::ostringstream js;
  js << "{\"controller\": \"" << rclrc::toString(cfg.kind) << "\", \"alpha\": " << num(cfg.alpha)
     << ", \"filter_order\": " << cfg.filter_order
     << ", \"log\": " << jsonString(std::filesystem::path(p.log.source).filename().string()) << ",\n " << splitJson(p)
     << ", \"tau_hold\": \"" << rclrc::toString(p.id.tau_hold) << "\", \"qd_noise\": "
     << (cfg.qd_noise.size() ? numList(cfg.qd_noise) : std::string("null")) << ", \"qd_noise_estimate\": "
     << numList(rclrc::estimateQdNoise(p.log)) << ",\n \"validation_rel_rms\": {\"5\": " << num(s5)
     << ", \"10\": " << num(s10) << ", \"end\": " << num(se) << "}, \"batch_af_validation_rel_rms\": " << num(saf)
     << ",\n \"steps\": " << r.steps << ", \"selections\": " << r.selections << ", \"wall_s\": " << num(r.wall_s) << "}\n";
  writeAtomically(a.out + "/replay.csv", csv.str());
  writeAtomically(a.out + "/replay.json", js.str());
  std::printf("wrote %s/replay.csv, %s/replay.json\n", a.out.c_str(), a.out.c_str());
  return 0;
}

}  // namespace rclrc_cli
