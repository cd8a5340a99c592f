#include "linalg/svd.h"

#include <string>

#include "core/error.h"

namespace snaprom {

void SvdOptions::validate() const {
  if (rank < 0) throw OptionError("rank", std::to_string(rank), "must be >= 0 (0 = all, exact only)");
  if (exact_below < 0) throw OptionError("exact_below", std::to_string(exact_below), "must be >= 0");
  if (method == Method::kRandomized && rank == 0)
    throw OptionError("rank", "0", "the randomized SVD needs a rank >= 1");
  RandomizedSvdOptions r = randomized;
  r.rank = std::max<Eigen::Index>(rank, 1);
  r.validate();
  ExactSvdOptions e = exact;
  e.rank = rank;
  e.validate();
}

SvdOptions::Method chooseSvdMethod(Eigen::Index m, Eigen::Index n, const SvdOptions& options) {
  if (options.method != SvdOptions::Method::kAuto) return options.method;
  const Eigen::Index kmin = std::min(m, n);
  if (options.rank == 0 || kmin <= options.exact_below ||
      4 * (options.rank + options.randomized.oversampling) >= kmin)
    return SvdOptions::Method::kExact;
  return SvdOptions::Method::kRandomized;
}

namespace {
RandomizedSvdOptions randomizedOptions(const SvdOptions& o) {
  RandomizedSvdOptions r = o.randomized;
  r.rank = o.rank;
  return r;
}
ExactSvdOptions exactOptions(const SvdOptions& o) {
  ExactSvdOptions e = o.exact;
  e.rank = o.rank;
  return e;
}
}  // namespace

SvdResult svd(const Eigen::Ref<const Eigen::MatrixXd>& A, const SvdOptions& options) {
  options.validate();
  if (chooseSvdMethod(A.rows(), A.cols(), options) == SvdOptions::Method::kExact)
    return exactSvd(A, exactOptions(options));
  return randomizedSvd(A, randomizedOptions(options));
}

SvdResult svd(const LinearOperator& A, const SvdOptions& options) {
  options.validate();
  const Eigen::Index m = A.rows(), n = A.cols();
  if (chooseSvdMethod(m, n, options) == SvdOptions::Method::kRandomized)
    return randomizedSvd(A, randomizedOptions(options));
  if (static_cast<double>(m) * static_cast<double>(n) > static_cast<double>(options.max_dense_entries))
    throw InputError("svd: the exact SVD of the " + std::to_string(m) + " x " + std::to_string(n) +
                     " operator needs " + std::to_string(m * n) + " entries > max_dense_entries = " +
                     std::to_string(options.max_dense_entries) + "; use the randomized method with a rank");
  Eigen::MatrixXd dense(m, n);
  A.apply(Eigen::MatrixXd::Identity(n, n), dense);
  SvdResult res = exactSvd(dense, exactOptions(options));
  res.passes = 1;
  return res;
}

}  // namespace snaprom
