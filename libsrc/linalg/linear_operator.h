#pragma once
// Matrix-free operator concept (docs/design.md §3; Spectra MatOp pattern): randomized SVD, Gramian and
// projection code talk to rows()/cols()/apply()/applyTranspose() so that the same algorithm runs on
// an in-memory matrix, a column-stack of several grid points' snapshot sets, or HDF5 data streamed
// in chunks (io/streamed_operator.h).
#include <Eigen/Dense>
#include <memory>
#include <vector>

namespace snaprom {

class LinearOperator {
 public:
  virtual ~LinearOperator() = default;
  virtual Eigen::Index rows() const = 0;
  virtual Eigen::Index cols() const = 0;
  // Y = A X, with X cols() × k and Y rows() × k (Y is resized by the caller).
  virtual void apply(const Eigen::Ref<const Eigen::MatrixXd>& X, Eigen::Ref<Eigen::MatrixXd> Y) const = 0;
  // X = Aᵀ Y, with Y rows() × k and X cols() × k.
  virtual void applyTranspose(const Eigen::Ref<const Eigen::MatrixXd>& Y,
                              Eigen::Ref<Eigen::MatrixXd> X) const = 0;
  // Y = A X and Z = Aᵀ Y: the two products of a randomized-SVD power step (HMT 2011 Alg. 4.3;
  // linalg/randomized_svd.h). The default makes the two calls (two passes); an operator that can do
  // both in one read of its data overrides it (DenseOperator: linalg/skinny_products.h when the CPU
  // has AVX-512F), still counting two passes. Y and Z are resized.
  virtual void applyNormal(const Eigen::Ref<const Eigen::MatrixXd>& X, Eigen::MatrixXd& Y,
                           Eigen::MatrixXd& Z) const {
    Y.resize(rows(), X.cols());
    Z.resize(cols(), X.cols());
    apply(X, Y);
    applyTranspose(Y, Z);
  }
  // Number of complete passes over the data made so far (for bandwidth accounting).
  virtual long passes() const { return passes_; }

 protected:
  mutable long passes_ = 0;
};

// Wraps an in-memory matrix (not owned: the matrix must outlive the operator).
class DenseOperator final : public LinearOperator {
 public:
  explicit DenseOperator(const Eigen::Ref<const Eigen::MatrixXd>& A) : A_(A) {}
  Eigen::Index rows() const override { return A_.rows(); }
  Eigen::Index cols() const override { return A_.cols(); }
  void apply(const Eigen::Ref<const Eigen::MatrixXd>& X, Eigen::Ref<Eigen::MatrixXd> Y) const override {
    Y.noalias() = A_ * X;
    ++passes_;
  }
  void applyTranspose(const Eigen::Ref<const Eigen::MatrixXd>& Y,
                      Eigen::Ref<Eigen::MatrixXd> X) const override {
    X.noalias() = A_.transpose() * Y;
    ++passes_;
  }
  void applyNormal(const Eigen::Ref<const Eigen::MatrixXd>& X, Eigen::MatrixXd& Y,
                   Eigen::MatrixXd& Z) const override;  // linear_operator.cc
  const Eigen::Ref<const Eigen::MatrixXd>& matrix() const { return A_; }

 private:
  Eigen::Ref<const Eigen::MatrixXd> A_;
};

// Column-stack [A_1 … A_m] of operators with equal row counts (e.g. X0 of every grid point for the
// IOROM basis, or BMD's stacked per-point bases). Blocks are not owned.
class StackedOperator final : public LinearOperator {
 public:
  explicit StackedOperator(std::vector<const LinearOperator*> blocks);
  Eigen::Index rows() const override { return rows_; }
  Eigen::Index cols() const override { return cols_; }
  void apply(const Eigen::Ref<const Eigen::MatrixXd>& X, Eigen::Ref<Eigen::MatrixXd> Y) const override;
  void applyTranspose(const Eigen::Ref<const Eigen::MatrixXd>& Y,
                      Eigen::Ref<Eigen::MatrixXd> X) const override;

 private:
  std::vector<const LinearOperator*> blocks_;
  std::vector<Eigen::Index> offsets_;
  Eigen::Index rows_ = 0, cols_ = 0;
};

}  // namespace snaprom
