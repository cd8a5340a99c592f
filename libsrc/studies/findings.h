#pragma once
// The qualitative findings of seed 003 Sec. 4, checked on a comparison's numbers and stated with them:
//   low_order    BMD has the lowest error at low orders (Figs. 2, 4);
//   convergence  the methods converge at high orders (Sec. 4.2);
//   bank_cost    aDMDc needs its bank of parallel local models at run time (Sec. 2.2);
//   grid_density coarse grids hurt the matrix-interpolating IOROM / BMD more than aDMDc at some
//                orders (Fig. 5, Sec. 4.3.3).
// Every statement is built from the error curves and diagnostics of the CompareResult; whether it
// agrees with the paper is decided from the same numbers (nothing here is a fixed sentence).
#include <map>
#include <string>
#include <vector>

#include "studies/compare.h"

namespace snaprom {

struct FindingsOptions {
  int low_order_max = 10;        // "low order" = n_z ≤ this (seed 003 Fig. 2: the first ~10 orders)
  int high_orders = 5;           // "high order" = the last this-many common orders
  double converged_ratio = 2.0;  // converged when median(max/min error over methods) < this
  double degraded_ratio = 2.0;   // an order counts as hurt by the coarse grid when e_coarse > this·e_fine
  std::vector<int> orders;       // the orders of the comparison (ascending)
  int detail_order = 14;         // order of the cost measurement
  std::size_t grid_points = 0;   // n_g of the full grid (bank size)
  long state_dimension = 0;      // n_x (lifted states of the bank)
};

struct Finding {
  std::string key;      // low_order, convergence, bank_cost, grid_density
  bool agrees = false;  // with seed 003 (bank_cost: always true, it is a property of the method)
  std::map<std::string, double> values;  // the numbers the statement is made of
  std::string text;                      // Markdown sentence(s) with the numbers
};

// Findings that the result's curves support (a finding whose inputs are missing is left out).
// Uses r.curves, r.primary_output, r.sim_seconds_per_step and r.diagnostics.
std::vector<Finding> paperFindings(const CompareResult& r, const FindingsOptions& options);

}  // namespace snaprom
