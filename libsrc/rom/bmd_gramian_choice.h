#pragma once
// The identified-model Gramian order r_g of BMD chosen from the data (issue 16): the seed authors
// fix r_g = 40 (docs/design.md §4.4), but on their own FlexWing runs the held-out error depends strongly on
// r_g and nothing in their method chooses it. Here every candidate r_g is scored by leave-one-point-out
// prediction: for each interior grid point h, BMD is fitted on the other points at the requested
// orders and the interpolated frozen model at ρ_h predicts h's training runs from z = 0; the score
// is the geometric mean over the orders of the mean (over held-out points and outputs) relative
// output error. Only interior points are held out (interpolation, as the model will be used).
// Optionally L_c is kept fixed (impulse runs) and only L_o comes from the identified model.
#include <limits>
#include <string>
#include <vector>

#include "gramian/model_gramian.h"
#include "rom/bmd.h"

namespace snaprom {

struct GramianOrderChoiceOptions {
  // Candidate orders r_g (those above a point's numerical rank of X0 are skipped).
  std::vector<int> candidates = {30, 40, 50, 60, 70, 80};
  // Order used when it cannot be chosen (fewer than 3 grid points: no interior point to hold out):
  // the seed authors' 40.
  int fallback_order = 40;
  void validate() const;
};

struct GramianOrderChoice {
  int order = 40;
  bool selected = false;        // false: fallback_order (reason says why)
  std::vector<int> candidates;  // scored candidates
  // Per candidate: geometric mean over the orders of the mean held-out output error in %
  // (+inf when an identified model was unstable or a fit failed at some point).
  std::vector<double> score;
  // Per candidate and order (same order as the fitted orders): mean held-out output error in %.
  std::vector<std::vector<double>> error;
  std::vector<int> orders;
  std::string reason;
  Warnings warnings;
  std::string summary() const;  // one line: chosen r_g, the scores
};

// Relative output errors ‖y_i − ŷ_i‖₂ / ‖y_i‖₂ in % (deviations Y0 of `s`, per output i) of the
// frozen local model `m` (e.g. LpvModel::at(ρ_h)) simulated from z = 0 over each run of `s` (U0, U1).
Eigen::VectorXd heldOutOutputErrors(const LocalModel& m, const SnapshotSet& s);

// `lc` (optional, one per point): fixed controllability factors (impulse runs); then only L_o is
// taken from the identified model of each candidate order. Throws InputError for invalid options.
GramianOrderChoice chooseIdentifiedGramianOrder(const RomData& data, const std::vector<int>& orders,
                                                const BmdOptions& bmd,
                                                const IdentifiedGramianOptions& identified,
                                                const GramianOrderChoiceOptions& options = {},
                                                const std::vector<Eigen::MatrixXd>* lc = nullptr);

}  // namespace snaprom
