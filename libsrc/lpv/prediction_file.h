#pragma once
// The prediction file `snaprom simulate -o P.h5` writes: root attributes format =
// "snaprom-prediction", version 1, model, input, run, method, dt, created_by (and, when the run had
// recorded outputs, error_percent and error_percent_absolute per output); datasets y, u, rho and the
// optional z (reduced states) and x (lifted states), time-major like the dataset files.
#include <Eigen/Dense>
#include <optional>
#include <string>
#include <vector>

namespace snaprom {

struct PredictionFileContent {
  std::string model, input, run, method, created_by;
  double dt = 0.0;
  Eigen::MatrixXd y, u, rho, z, x;  // z, x: empty = not written
  std::optional<std::vector<double>> error_percent, error_percent_absolute;
};

// Writes atomically (io/atomic_file.h); `inputs` are files that must not be overwritten.
void writePredictionFile(const PredictionFileContent& content, const std::string& path,
                         const std::vector<std::string>& inputs = {});

}  // namespace snaprom
