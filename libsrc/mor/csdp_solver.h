#pragma once
// Semidefinite programs solved by CSDP (B. Borchers, "CSDP, a C library for semidefinite
// programming", Optim. Methods Softw. 11 (1999); Debian package coinor-csdp), called as the `csdp`
// program on a temporary SDPA sparse file. The problem is SDPA's form in the variables y:
//   minimize cᵀy  subject to  Σ_i y_i F_{i,b} − F_{0,b} ⪰ 0 for every block b
// (CSDP's "dual" problem; its primal is max tr(F₀X) s.t. tr(F_i X) = c_i, X ⪰ 0).
#include <Eigen/Dense>
#include <string>
#include <vector>

namespace snaprom {

struct SdpProblem {
  Eigen::Index variables = 0;             // m = size of y
  std::vector<Eigen::Index> block_sizes;  // square blocks, all > 0
  Eigen::VectorXd c;                      // m
  struct Entry {
    Eigen::Index matrix, block, row, col;  // matrix 0 = F₀, 1…m = F_i; 0-based block, row ≤ col
    double value;
  };
  std::vector<Entry> entries;
  // Appends the nonzero upper-triangle entries of the symmetric F (block_sizes[block] square).
  void add(Eigen::Index matrix, Eigen::Index block, const Eigen::Ref<const Eigen::MatrixXd>& F);
  // Throws InputError naming the entry when an index is out of range or a value not finite.
  void validate() const;
};

struct CsdpOptions {
  std::string executable = "csdp";  // looked up on PATH
  // Lines of the solver's output kept in SdpSolution::log (the tail).
  int log_lines = 20;
  void validate() const;
};

// CSDP's exit codes (csdp(1)): 0 success, 1 primal infeasible, 2 dual infeasible, 3 partial
// success (solution found, full accuracy not reached), 4 maximum iterations, 5/6 stuck at the edge
// of primal/dual feasibility, 7 lack of progress, 8 singular X, Z or O, 9 NaN or Inf.
struct SdpSolution {
  int code = -1;              // -1: the program could not be run or its solution not read
  bool has_solution = false;  // y was read (codes 0 and 3, and any code that wrote a solution)
  Eigen::VectorXd y;
  std::string message;  // what went wrong, for code ≠ 0
  std::string log;      // tail of the program's output
};

// Writes the problem to a fresh temporary directory, runs the program there and reads y back; the
// directory is removed. Never throws for solver trouble (reported in the solution); throws
// InputError for an invalid problem or options.
SdpSolution solveWithCsdp(const SdpProblem& problem, const CsdpOptions& options = {});

}  // namespace snaprom
