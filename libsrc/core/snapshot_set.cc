#include "core/snapshot_set.h"

#include "core/error.h"

namespace snaprom {

const char* toString(TrimSource s) {
  switch (s) {
    case TrimSource::file:
      return "file";
    case TrimSource::first:
      return "first";
    case TrimSource::mean:
      return "mean";
    case TrimSource::zero:
      return "zero";
  }
  return "file";
}

TrimSource trimSourceFromString(const std::string& s) {
  if (s == "file") return TrimSource::file;
  if (s == "first") return TrimSource::first;
  if (s == "mean") return TrimSource::mean;
  if (s == "zero") return TrimSource::zero;
  throw OptionError("trim", s, "expected file, first, mean or zero");
}

void SnapshotOptions::validate() const {
  if (output_lag != 0 && output_lag != 1)
    throw OptionError("output_lag", std::to_string(output_lag), "must be 0 or 1");
  if (skip < 0) throw OptionError("skip", std::to_string(skip), "must be >= 0");
}

SnapshotSet SnapshotSet::build(const std::vector<Trajectory>& runs, const Trim* file_trim,
                               const SnapshotOptions& options, const std::string& what) {
  std::vector<const Trajectory*> p;
  p.reserve(runs.size());
  for (const auto& r : runs) p.push_back(&r);
  return build(p, file_trim, options, what);
}

namespace {

// Trim of one signal (x, u or y) according to `src`.
Eigen::VectorXd trimOf(TrimSource src, const char* signal, const Eigen::VectorXd* stored,
                       const std::vector<const Trajectory*>& runs, Eigen::MatrixXd Trajectory::*member,
                       int skip, int lag_for_mean, Eigen::Index n, const std::string& what) {
  switch (src) {
    case TrimSource::zero:
      return Eigen::VectorXd::Zero(n);
    case TrimSource::file:
      if (!stored || stored->size() == 0)
        throw InputError(what + ": no trim/" + signal +
                         " in the file (choose trim 'first', 'mean' or 'zero')");
      if (stored->size() != n)
        throw InputError(what + ": trim/" + signal + " has " + std::to_string(stored->size()) +
                         " entries, expected " + std::to_string(n));
      return *stored;
    case TrimSource::first:
      return ((*runs.front()).*member).col(skip);
    case TrimSource::mean: {
      // Column mean of the regression matrix of this signal (X0 for x; U0; Y0 with its lag).
      Eigen::VectorXd s = Eigen::VectorXd::Zero(n);
      Eigen::Index count = 0;
      for (const auto* r : runs) {
        const Eigen::MatrixXd& m = r->*member;
        const Eigen::Index np = m.cols() - skip - 1;
        s += m.middleCols(skip + lag_for_mean, np).rowwise().sum();
        count += np;
      }
      return s / static_cast<double>(count);
    }
  }
  return Eigen::VectorXd::Zero(n);
}

}  // namespace

SnapshotSet SnapshotSet::build(const std::vector<const Trajectory*>& runs, const Trim* file_trim,
                               const SnapshotOptions& options, const std::string& what) {
  options.validate();
  if (runs.empty()) throw InputError(what + ": no runs to build snapshots from");
  const Trajectory& r0 = *runs.front();
  const Eigen::Index nx = r0.x.rows(), nu = r0.u.rows(), ny = r0.y.rows();
  Eigen::Index total = 0;
  for (const auto* r : runs) {
    const std::string rn = what + "/runs/" + r->name;
    if (r->x.rows() != nx)
      throw InputError(rn + "/x: " + std::to_string(r->x.rows()) + " states, expected " + std::to_string(nx));
    if (r->u.rows() != nu)
      throw InputError(rn + "/u: " + std::to_string(r->u.rows()) + " inputs, expected " + std::to_string(nu));
    if (r->y.rows() != ny)
      throw InputError(rn + "/y: " + std::to_string(r->y.rows()) + " outputs, expected " +
                       std::to_string(ny));
    const Eigen::Index T = r->x.cols();
    if (r->u.cols() != T || (ny > 0 && r->y.cols() != T))
      throw InputError(rn + ": x has " + std::to_string(T) + " samples, u " + std::to_string(r->u.cols()) +
                       ", y " + std::to_string(r->y.cols()) + "; they must be equal");
    if (T - options.skip < 2)
      throw InputError(rn + ": " + std::to_string(T) + " samples (after skipping " +
                       std::to_string(options.skip) + "); need at least 2 to form a snapshot pair");
    total += T - options.skip - 1;
  }

  SnapshotSet s;
  s.trim.x = trimOf(options.state_trim, "x", file_trim ? &file_trim->x : nullptr, runs, &Trajectory::x,
                    options.skip, 0, nx, what);
  s.trim.u = trimOf(options.input_trim, "u", file_trim ? &file_trim->u : nullptr, runs, &Trajectory::u,
                    options.skip, 0, nu, what);
  s.trim.y = trimOf(options.output_trim, "y", file_trim ? &file_trim->y : nullptr, runs, &Trajectory::y,
                    options.skip, options.output_lag, ny, what);

  s.X0.resize(nx, total);
  s.X1.resize(nx, total);
  s.U0.resize(nu, total);
  s.U1.resize(nu, total);
  s.Y0.resize(ny, total);
  Eigen::Index col = 0;
  const int k0 = options.skip, lag = options.output_lag;
  for (const auto* r : runs) {
    const Eigen::Index np = r->x.cols() - k0 - 1;
    s.run_offsets.push_back(col);
    s.run_names.push_back(r->name);
    s.X0.middleCols(col, np) = r->x.middleCols(k0, np).colwise() - s.trim.x;
    s.X1.middleCols(col, np) = r->x.middleCols(k0 + 1, np).colwise() - s.trim.x;
    s.U0.middleCols(col, np) = r->u.middleCols(k0, np).colwise() - s.trim.u;
    s.U1.middleCols(col, np) = r->u.middleCols(k0 + 1, np).colwise() - s.trim.u;
    if (ny > 0) s.Y0.middleCols(col, np) = r->y.middleCols(k0 + lag, np).colwise() - s.trim.y;
    col += np;
  }
  s.run_offsets.push_back(col);
  return s;
}

}  // namespace snaprom
