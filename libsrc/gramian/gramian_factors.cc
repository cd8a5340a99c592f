#include "gramian/gramian_factors.h"

#include <cstring>
#include <sstream>

#include "core/error.h"
#include "gramian/detail/dense_numerics.h"

namespace snaprom {

void GramianCheckOptions::validate() const {
  if (!(decay_tolerance > 0 && decay_tolerance < 1))
    throw OptionError("decay_tolerance", std::to_string(decay_tolerance), "must be in (0, 1)");
  if (!(hsv_decay_tolerance > 0 && hsv_decay_tolerance < 1))
    throw OptionError("hsv_decay_tolerance", std::to_string(hsv_decay_tolerance), "must be in (0, 1)");
}

Eigen::MatrixXd hankelMatrix(const Eigen::Ref<const Eigen::MatrixXd>& Lc,
                             const Eigen::Ref<const Eigen::MatrixXd>& Lo) {
  if (Lc.rows() != Lo.rows())
    throw InputError("Hankel matrix: L_c has " + std::to_string(Lc.rows()) + " rows, L_o " +
                     std::to_string(Lo.rows()));
  if (Lc.rows() == Lc.cols() && Lc.isLowerTriangular(0.0))
    return Lc.transpose().triangularView<Eigen::Upper>() * Lo;
  return Lc.transpose() * Lo;
}

Eigen::VectorXd hankelSingularValues(const Eigen::Ref<const Eigen::MatrixXd>& Lc,
                                     const Eigen::Ref<const Eigen::MatrixXd>& Lo) {
  if (Lc.rows() != Lo.rows())
    throw InputError("Hankel singular values: L_c has " + std::to_string(Lc.rows()) + " rows, L_o " +
                     std::to_string(Lo.rows()));
  return exactSvd(hankelMatrix(Lc, Lo), internal::leadingSvdOptions(0, false, false)).S;  // values only
}

namespace {

std::uint64_t fnv(const Eigen::Ref<const Eigen::MatrixXd>& A, std::uint64_t h) {
  constexpr std::uint64_t prime = 0x100000001b3ULL;
  auto mix = [&](std::uint64_t w) { h = (h ^ w) * prime; };
  mix(static_cast<std::uint64_t>(A.rows()));
  mix(static_cast<std::uint64_t>(A.cols()));
  for (Eigen::Index j = 0; j < A.cols(); ++j)
    for (Eigen::Index i = 0; i < A.rows(); ++i) {
      std::uint64_t w;
      std::memcpy(&w, &A.coeffRef(i, j), sizeof w);
      mix(w);
    }
  return h;
}

}  // namespace

std::uint64_t gramianFingerprint(const Eigen::Ref<const Eigen::MatrixXd>& Lc,
                                 const Eigen::Ref<const Eigen::MatrixXd>& Lo) {
  return fnv(Lo, fnv(Lc, 0xcbf29ce484222325ULL));
}

std::shared_ptr<const LeadingSvd> GramianFactors::hankelFactorization() const {
  if (!hankel || hankel->rows() != Lc.cols() || hankel->cols() != Lo.cols()) return nullptr;
  return gramianFingerprint(Lc, Lo) == hankel_key ? hankel : nullptr;
}

void appendHsvWarnings(const Eigen::Ref<const Eigen::VectorXd>& hsv, Eigen::Index nx,
                       const GramianCheckOptions& check, const std::string& what, Warnings& warnings) {
  if (hsv.size() == 0 || !(hsv(0) > 0)) {
    warnings.push_back({"zero_hsv", what + ": all Hankel singular values are zero (L_c ⟂ L_o)"});
    return;
  }
  const double ratio = hsv(hsv.size() - 1) / hsv(0);
  if (ratio > check.hsv_decay_tolerance && hsv.size() < nx) {
    std::ostringstream os;
    os << what << ": Hankel singular values have not decayed (σ_last/σ_1 = " << ratio << " > "
       << check.hsv_decay_tolerance << " with " << hsv.size()
       << " values); the factors may miss part of the dynamics";
    warnings.push_back({"hsv_not_decayed", os.str()});
  }
}

GramianFactors makeGramianFactors(GramianFactorPart c, GramianFactorPart o, const std::string& source,
                                  const GramianCheckOptions& check, const std::string& what) {
  check.validate();
  if (c.L.cols() == 0 || o.L.cols() == 0)
    throw InputError(what + ": empty Gramian factor (L_c has " + std::to_string(c.L.cols()) +
                     " columns, L_o " + std::to_string(o.L.cols()) + ")");
  if (c.L.rows() != o.L.rows())
    throw InputError(what + ": L_c has " + std::to_string(c.L.rows()) + " rows (states), L_o " +
                     std::to_string(o.L.rows()));
  if (!c.L.allFinite() || !o.L.allFinite())
    throw NumericalError(what + ": Gramian factor contains NaN or Inf");
  GramianFactors g;
  g.source = source;
  g.Lc = std::move(c.L);
  g.Lo = std::move(o.L);
  g.decay_c = c.worst_decay;
  g.decay_o = o.worst_decay;
  for (auto* part : {&c, &o}) {
    g.warnings.insert(g.warnings.end(), part->warnings.begin(), part->warnings.end());
    g.timings.insert(g.timings.end(), part->timings.begin(), part->timings.end());
  }
  {
    ScopedTimer t(g.timings, "hsv");
    // The same factorization as hankelSingularValues (exactSvd kLeading), kept for BMD's vectors.
    g.hankel = std::make_shared<const LeadingSvd>(hankelMatrix(g.Lc, g.Lo));
    g.hsv = g.hankel->singularValues();
    g.hankel_key = gramianFingerprint(g.Lc, g.Lo);
  }
  appendHsvWarnings(g.hsv, g.nx(), check, what, g.warnings);
  return g;
}

std::string GramianFactors::summary() const {
  std::ostringstream os;
  os.precision(4);
  os << "Gramian factors (" << source << "): n_x = " << nx() << ", L_c " << Lc.cols() << " columns, L_o "
     << Lo.cols() << " columns; " << hsv.size() << " Hankel singular values";
  if (hsv.size()) {
    os << " [";
    for (Eigen::Index i = 0; i < std::min<Eigen::Index>(hsv.size(), 5); ++i) os << (i ? ", " : "") << hsv(i);
    if (hsv.size() > 5) os << ", …, " << hsv(hsv.size() - 1);
    os << "]";
  }
  os << "; worst run decay c/o = " << decay_c << "/" << decay_o << "; " << warnings.size() << " warning(s)";
  for (const auto& w : warnings) os << "\n  warning [" << w.code << "] " << w.message;
  return os.str();
}

}  // namespace snaprom
