#pragma once
// Discrete "1 − cos" gust: w(t) = (w0/2)(1 − cos(2π (t − t0)/T_g)) for t0 ≤ t ≤ t0 + T_g, else 0.
// With a gust gradient distance H (m) at airspeed V the duration is T_g = 2H/V (CS-25.341 form).
#include <Eigen/Dense>

namespace snaprom::signals {

struct OneMinusCosineGustOptions {
  int samples = 501;
  double dt = 0.006;       // s
  double amplitude = 1.0;  // peak value w0 (m/s, or rad when used as a gust angle of attack)
  double start = 0.0;      // t0 (s)
  double duration = 0.1;   // T_g (s)

  void validate() const;
};

// 1 × samples row.
Eigen::RowVectorXd oneMinusCosineGust(const OneMinusCosineGustOptions& options);

// T_g = 2H/V; throws OptionError for H ≤ 0 or V ≤ 0.
double gustDuration(double gradient_distance, double speed);

}  // namespace snaprom::signals
