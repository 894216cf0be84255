// CSV joint logs (identification/log.hpp).
#include "rclrc/identification/log.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace rclrc {

namespace {

[[noreturn]] void fail(const std::string& source, long line, const std::string& what) {
  throw LoadError(source + ": line " + std::to_string(line) + ": " + what);
}

// Splits one line into cells (no quoting: a log is numbers only); strips a trailing CR.
void splitCells(std::string_view line, std::vector<std::string_view>& cells) {
  cells.clear();
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    std::string_view cell = line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    while (!cell.empty() && (cell.front() == ' ' || cell.front() == '\t')) cell.remove_prefix(1);
    while (!cell.empty() && (cell.back() == ' ' || cell.back() == '\t')) cell.remove_suffix(1);
    cells.push_back(cell);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
}

// Parses "<prefix><j>" with j ≥ 1; returns j or 0.
int numbered(std::string_view name, std::string_view prefix) {
  if (name.size() <= prefix.size() || name.substr(0, prefix.size()) != prefix) return 0;
  int j = 0;
  const char* b = name.data() + prefix.size();
  const char* e = name.data() + name.size();
  const auto r = std::from_chars(b, e, j);
  if (r.ec != std::errc() || r.ptr != e || j < 1 || *b == '0') return 0;
  return j;
}

}  // namespace

double JointLog::medianStep() const {
  if (t.size() < 2) return 0.0;
  std::vector<double> d(static_cast<std::size_t>(t.size() - 1));
  for (Eigen::Index k = 1; k < t.size(); ++k) d[static_cast<std::size_t>(k - 1)] = t[k] - t[k - 1];
  std::nth_element(d.begin(), d.begin() + static_cast<long>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

std::vector<JointLog::Gap> JointLog::gaps(double threshold) const {
  std::vector<Gap> out;
  for (Eigen::Index k = 1; k < t.size(); ++k)
    if (t[k] - t[k - 1] > threshold) out.push_back({static_cast<int>(k), t[k - 1], t[k] - t[k - 1]});
  return out;
}

JointLog parseJointLog(const std::string& text, const std::string& source, int expected_dof) {
  std::vector<std::string_view> cells;
  std::string_view all(text);
  std::size_t pos = 0;
  long line_no = 0;
  auto nextLine = [&](std::string_view& line) {
    if (pos >= all.size()) return false;
    const std::size_t nl = all.find('\n', pos);
    line = all.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
    pos = nl == std::string_view::npos ? all.size() : nl + 1;
    ++line_no;
    return true;
  };
  std::string_view line;
  if (!nextLine(line)) throw LoadError(source + ": empty log (expected a header t, q1..qn, qd1..qn, tau1..taun)");
  splitCells(line, cells);
  const std::vector<std::string> header(cells.begin(), cells.end());
  const int C = static_cast<int>(header.size());
  int col_t = -1;
  std::map<int, int> cq, cqd, ctau;  // joint number -> column
  std::map<std::string, int> seen;
  for (int c = 0; c < C; ++c) {
    const std::string& h = header[static_cast<std::size_t>(c)];
    if (h.empty()) fail(source, 1, "column " + std::to_string(c + 1) + ": empty column name");
    if (!seen.emplace(h, c).second) fail(source, 1, "column " + std::to_string(c + 1) + " (" + h + "): duplicate column name");
    if (h == "t") col_t = c;
    else if (int j = numbered(h, "qd")) cqd[j] = c;
    else if (int j2 = numbered(h, "q")) cq[j2] = c;
    else if (int j3 = numbered(h, "tau")) ctau[j3] = c;
  }
  if (col_t < 0) fail(source, 1, "missing column t (expected a header t, q1..qn, qd1..qn, tau1..taun)");
  const int n = static_cast<int>(cq.size());
  if (n == 0) fail(source, 1, "missing columns q1..qn");
  for (const auto& [name, cols] : {std::pair<const char*, std::map<int, int>*>{"q", &cq}, {"qd", &cqd}, {"tau", &ctau}}) {
    for (int j = 1; j <= n; ++j)
      if (!cols->count(j)) fail(source, 1, std::string("missing column ") + name + std::to_string(j) + " (" +
                                              std::to_string(n) + " joints from q1..q" + std::to_string(n) + ")");
    if (static_cast<int>(cols->size()) != n)
      fail(source, 1, std::string("column ") + name + std::to_string(cols->rbegin()->first) +
                          ": joint count differs from q1..q" + std::to_string(n));
  }
  if (expected_dof >= 1 && n != expected_dof)
    fail(source, 1, "the log has " + std::to_string(n) + " joints, the robot " + std::to_string(expected_dof));

  std::vector<double> values;  // row-major K × C
  values.reserve(text.size() / 8);
  long first_data_line = line_no + 1, blank_at = 0;
  while (nextLine(line)) {
    std::string_view body = line;
    if (!body.empty() && body.back() == '\r') body.remove_suffix(1);
    if (body.find_first_not_of(" \t") == std::string_view::npos) {
      if (!blank_at) blank_at = line_no;
      continue;
    }
    if (blank_at) fail(source, blank_at, "blank line inside the data");
    splitCells(line, cells);
    if (static_cast<int>(cells.size()) != C)
      fail(source, line_no, std::string(cells.size() < static_cast<std::size_t>(C) ? "missing" : "extra") +
                                " cells: expected " + std::to_string(C) + " columns, got " + std::to_string(cells.size()));
    for (int c = 0; c < C; ++c) {
      const std::string_view cell = cells[static_cast<std::size_t>(c)];
      double v = 0.0;
      const char* b = cell.data();
      const char* e = cell.data() + cell.size();
      if (!cell.empty() && *b == '+') ++b;
      const auto r = std::from_chars(b, e, v);
      const std::string where = "column " + std::to_string(c + 1) + " (" + header[static_cast<std::size_t>(c)] + "): ";
      if (cell.empty() || r.ec != std::errc() || r.ptr != e) {
        if (r.ec == std::errc::result_out_of_range) fail(source, line_no, where + "value out of range '" + std::string(cell) + "'");
        fail(source, line_no, where + "not a number '" + std::string(cell) + "'");
      }
      if (!std::isfinite(v)) fail(source, line_no, where + "not finite '" + std::string(cell) + "'");
      values.push_back(v);
    }
    const std::size_t K = values.size() / static_cast<std::size_t>(C);
    if (K >= 2) {
      const double tk = values[(K - 1) * static_cast<std::size_t>(C) + static_cast<std::size_t>(col_t)];
      const double tp = values[(K - 2) * static_cast<std::size_t>(C) + static_cast<std::size_t>(col_t)];
      if (!(tk > tp))
        fail(source, line_no, "column " + std::to_string(col_t + 1) + " (t): time does not increase (" +
                                  std::to_string(tp) + " then " + std::to_string(tk) + ")");
    }
  }
  const Eigen::Index K = static_cast<Eigen::Index>(values.size() / static_cast<std::size_t>(C));
  if (K < 2) fail(source, first_data_line, "a log needs at least 2 samples, got " + std::to_string(K));
  JointLog log;
  log.source = source;
  log.t.resize(K);
  log.q.resize(K, n);
  log.qd.resize(K, n);
  log.tau.resize(K, n);
  for (Eigen::Index k = 0; k < K; ++k) {
    const double* row = values.data() + k * C;
    log.t[k] = row[col_t];
    for (int j = 1; j <= n; ++j) {
      log.q(k, j - 1) = row[cq[j]];
      log.qd(k, j - 1) = row[cqd[j]];
      log.tau(k, j - 1) = row[ctau[j]];
    }
  }
  return log;
}

// Not readTextFile: its size limit is for model and config files (64 MiB), and a long 1 kHz log exceeds it
// (about 0.25 MB per second of a 7-joint log).
JointLog loadJointLog(const std::string& path, int expected_dof) {
  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(st)) throw LoadError(path + ": cannot open log (no such file)");
  if (!std::filesystem::is_regular_file(st)) throw LoadError(path + ": cannot read log (not a regular file)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw LoadError(path + ": cannot open log");
  std::stringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw LoadError(path + ": cannot read log");
  return parseJointLog(ss.str(), path, expected_dof);
}

}  // namespace rclrc
