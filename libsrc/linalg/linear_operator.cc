#include "linalg/linear_operator.h"

#include <string>

#include "core/error.h"
#include "linalg/skinny_products.h"

namespace snaprom {

void DenseOperator::applyNormal(const Eigen::Ref<const Eigen::MatrixXd>& X, Eigen::MatrixXd& Y,
                                Eigen::MatrixXd& Z) const {
  if (!skinnyProductsAvailable()) {
    LinearOperator::applyNormal(X, Y, Z);
    return;
  }
  skinnyProducts(A_, X, Y, &Z);
  passes_ += 2;
}

StackedOperator::StackedOperator(std::vector<const LinearOperator*> blocks) : blocks_(std::move(blocks)) {
  if (blocks_.empty()) throw InputError("StackedOperator: no blocks");
  rows_ = blocks_.front()->rows();
  for (std::size_t i = 0; i < blocks_.size(); ++i) {
    if (blocks_[i]->rows() != rows_)
      throw InputError("StackedOperator: block " + std::to_string(i) + " has " +
                       std::to_string(blocks_[i]->rows()) + " rows, expected " + std::to_string(rows_));
    offsets_.push_back(cols_);
    cols_ += blocks_[i]->cols();
  }
}

void StackedOperator::apply(const Eigen::Ref<const Eigen::MatrixXd>& X, Eigen::Ref<Eigen::MatrixXd> Y) const {
  Y.setZero();
  Eigen::MatrixXd tmp(rows_, X.cols());
  for (std::size_t i = 0; i < blocks_.size(); ++i) {
    blocks_[i]->apply(X.middleRows(offsets_[i], blocks_[i]->cols()), tmp);
    Y += tmp;
  }
  ++passes_;
}

void StackedOperator::applyTranspose(const Eigen::Ref<const Eigen::MatrixXd>& Y,
                                     Eigen::Ref<Eigen::MatrixXd> X) const {
  for (std::size_t i = 0; i < blocks_.size(); ++i)
    blocks_[i]->applyTranspose(Y, X.middleRows(offsets_[i], blocks_[i]->cols()));
  ++passes_;
}

}  // namespace snaprom
