// Uses a few installed headers and library symbols; prints the interpolated value.
#include <snaprom/core/grid.h>
#include <snaprom/core/snapshot_set.h>

#include <cstdio>

int main() {
  const snaprom::Grid g = snaprom::Grid::fromValues({20.0, 30.0, 40.0}, "V");
  double v = 0;
  for (auto [i, w] : g.weights(25.0)) v += w * g.value(i);
  snaprom::Trajectory t;
  t.x = Eigen::MatrixXd::Random(3, 5);
  t.u = Eigen::MatrixXd::Random(1, 5);
  t.y = Eigen::MatrixXd::Random(2, 5);
  snaprom::SnapshotOptions o;
  o.state_trim = o.input_trim = o.output_trim = snaprom::TrimSource::mean;
  const auto s = snaprom::SnapshotSet::build(std::vector<snaprom::Trajectory>{t}, nullptr, o);
  std::printf("consumer ok %.6f %ld\n", v, static_cast<long>(s.pairs()));
  return (v == 25.0 && s.pairs() == 4) ? 0 : 1;
}
