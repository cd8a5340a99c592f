#include "rom/bmd_gramian_choice.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "core/error.h"

namespace snaprom {

void GramianOrderChoiceOptions::validate() const {
  if (candidates.empty()) throw OptionError("gramian_order_candidates", "[]", "must not be empty");
  for (int c : candidates)
    if (c < 1)
      throw OptionError("gramian_order_candidates", std::to_string(c), "every candidate must be >= 1");
  if (fallback_order < 1)
    throw OptionError("gramian_order_fallback", std::to_string(fallback_order), "must be >= 1");
}

std::string GramianOrderChoice::summary() const {
  std::ostringstream os;
  os << "identified-model Gramian order r_g = " << order;
  if (!selected) {
    os << " (" << reason << ")";
    return os.str();
  }
  os << ", chosen by leave-one-point-out prediction error (geometric mean over n_z of the mean held-out "
        "output error, %):";
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    os << " " << candidates[i] << ": ";
    if (std::isfinite(score[i]))
      os << std::setprecision(3) << score[i];
    else
      os << "failed";
  }
  return os.str();
}

namespace {
constexpr double kInfScore = std::numeric_limits<double>::infinity();
}

Eigen::VectorXd heldOutOutputErrors(const LocalModel& m, const SnapshotSet& s) {
  const Eigen::Index ny = s.ny();
  Eigen::VectorXd num = Eigen::VectorXd::Zero(ny), den = Eigen::VectorXd::Zero(ny);
  std::vector<Eigen::Index> off = s.run_offsets;
  if (off.size() < 2) off = {0, s.pairs()};
  const bool alg = m.algebraic();
  for (std::size_t r = 0; r + 1 < off.size(); ++r) {
    Eigen::VectorXd z = Eigen::VectorXd::Zero(m.nz());
    for (Eigen::Index k = off[r]; k < off[r + 1]; ++k) {
      Eigen::VectorXd y = m.H * z + m.D * s.U0.col(k);
      Eigen::VectorXd zn = m.F * z + m.G * s.U0.col(k);
      if (alg) {
        y += m.P * s.U1.col(k);
        zn += m.L * s.U1.col(k);
      }
      num += (s.Y0.col(k) - y).cwiseAbs2();
      den += s.Y0.col(k).cwiseAbs2();
      z = std::move(zn);
    }
  }
  Eigen::VectorXd e(ny);
  for (Eigen::Index i = 0; i < ny; ++i)
    e(i) = den(i) > 0 ? 100.0 * std::sqrt(num(i) / den(i)) : (num(i) > 0 ? kInfScore : 0.0);
  return e;
}

GramianOrderChoice chooseIdentifiedGramianOrder(const RomData& data, const std::vector<int>& orders,
                                                const BmdOptions& bmd,
                                                const IdentifiedGramianOptions& identified,
                                                const GramianOrderChoiceOptions& options,
                                                const std::vector<Eigen::MatrixXd>* lc) {
  options.validate();
  identified.validate();
  internal::checkOrders(orders);
  data.validate();
  GramianOrderChoice out;
  out.order = options.fallback_order;
  out.orders = orders;
  const std::size_t ng = data.points.size();
  if (lc && lc->size() != ng)
    throw InputError("gramian order choice: " + std::to_string(lc->size()) + " controllability factors for " +
                     std::to_string(ng) + " grid points");
  if (ng < 3 || data.grid.dimension() != 1) {
    out.reason = ng < 3
                     ? "fewer than 3 grid points: no interior point to hold out; the seed authors' order"
                     : "scheduling parameter with more than one entry: not chosen; the seed authors' order";
    return out;
  }
  const int nzmax = *std::max_element(orders.begin(), orders.end());
  for (int c : options.candidates) {
    IdentifiedGramianOptions io = identified;
    io.order = c;
    std::vector<GramianFactors> g(ng);
    bool ok = true;
    std::string why;
    for (std::size_t j = 0; j < ng && ok; ++j) {
      try {
        g[j] = gramianFactorsFromIdentifiedModel(data.points[j], io, internal::pointName(data, j));
        if (lc) {
          GramianFactorPart pc, po;
          pc.L = (*lc)[j];
          po.L = std::move(g[j].Lo);
          g[j] = makeGramianFactors(std::move(pc), std::move(po), "impulse+identified", io.model.check,
                                    internal::pointName(data, j));
        }
        if (g[j].hsv.size() < nzmax) ok = false, why = "fewer HSVs than n_z";
      } catch (const Error& e) {
        ok = false;
        why = e.what();
      }
    }
    if (!ok) {
      out.warnings.push_back({"gramian_order_candidate_failed",
                              "gramian order choice: r_g = " + std::to_string(c) + " skipped: " + why});
      continue;
    }
    std::vector<double> err(orders.size(), 0.0);
    int held = 0;
    for (std::size_t h = 1; h + 1 < ng && ok; ++h) {
      RomData train;
      std::vector<double> rho;
      std::vector<GramianFactors> gt;
      for (std::size_t j = 0; j < ng; ++j)
        if (j != h) {
          train.points.push_back(data.points[j]);
          rho.push_back(data.grid.value(static_cast<Eigen::Index>(j)));
          gt.push_back(g[j]);
        }
      train.grid = Grid::fromValues(
          rho, data.grid.parameterNames().empty() ? "rho" : data.grid.parameterNames().front());
      try {
        const RomSweep s = fitBmdSweep(train, gt, bmd, orders);
        for (std::size_t i = 0; i < orders.size(); ++i) {
          const Eigen::VectorXd e = heldOutOutputErrors(
              s.fits[i].model.at(data.grid.value(static_cast<Eigen::Index>(h))), data.points[h]);
          const double m = e.mean();
          if (!std::isfinite(m)) ok = false;
          err[i] += m;
        }
        ++held;
      } catch (const Error& e) {
        ok = false;
        why = e.what();
      }
    }
    if (!ok) {
      out.warnings.push_back({"gramian_order_candidate_failed",
                              "gramian order choice: r_g = " + std::to_string(c) +
                                  " skipped: " + (why.empty() ? "non-finite held-out prediction" : why)});
      out.candidates.push_back(c);
      out.score.push_back(kInfScore);
      out.error.push_back(std::vector<double>(orders.size(), kInfScore));
      continue;
    }
    double logsum = 0;
    for (double& v : err) {
      v /= held;
      logsum += std::log(v);
    }
    out.candidates.push_back(c);
    out.score.push_back(std::exp(logsum / static_cast<double>(err.size())));
    out.error.push_back(err);
  }
  std::size_t best = out.score.size();
  for (std::size_t i = 0; i < out.score.size(); ++i)
    if (std::isfinite(out.score[i]) && (best == out.score.size() || out.score[i] < out.score[best])) best = i;
  if (best == out.score.size()) {
    out.reason = "no candidate order gave a finite held-out prediction; the seed authors' order";
    out.warnings.push_back({"gramian_order_not_chosen", "gramian order choice: " + out.reason});
    return out;
  }
  out.order = out.candidates[best];
  out.selected = true;
  out.reason = "chosen by leave-one-point-out prediction error";
  return out;
}

}  // namespace snaprom
