#pragma once
// IOROM (Annoni, Seiler 2017) with the algebraic extension of seed 003 eqs. (9)–(13), (21): one
// orthonormal basis Q for all grid points, [F G L; H D P]_j = [QᵀX1_j; Y0_j][QᵀX0_j; U0_j; U1_j]⁺,
// z̄_j = Qᵀx̄_j. Q is the POD of the column-stacked X0 of all points (default, as in seed 003
// Sec. 2.3) or built incrementally point by point. The model is state consistent (common basis).
#include <vector>

#include "rom/rom_common.h"

namespace snaprom {

enum class IoromBasis {
  stacked,      // POD of [X0_1 … X0_ng] (n_x × Σ n_s; one thin SVD)
  incremental,  // truncated SVD updated point by point: [Q S, X0_j] → SVD → keep the leading modes
                // (Gram–Schmidt-like, memory n_x × (r + n_s)); approximates `stacked`
};
const char* toString(IoromBasis b);
IoromBasis ioromBasisFromString(const std::string& s);

struct IoromOptions {
  int order = 10;  // n_z
  IoromBasis basis = IoromBasis::stacked;
  bool algebraic = true;          // L and P terms (U1 regressor)
  double regression_rtol = -1.0;  // pinv tolerance; < 0: MATLAB pinv default (authors)
  void validate() const;
};

// Fit at options.order. Throws InputError when n_z exceeds the rank of the stacked X0.
RomFit fitIorom(const RomData& data, const IoromOptions& options);
// Fits for every order in `orders` from one SVD (Q of the largest order, truncated).
RomSweep fitIoromSweep(const RomData& data, const IoromOptions& options, const std::vector<int>& orders);

}  // namespace snaprom
