// Writes the small seed corpus of the fuzz harnesses (DIR/<harness>/; scripts/fuzz.sh writes them at each run), all generated here by
// snaprom's own writers: no third-party files. Usage: fuzz_make_seeds DIR
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "io/dataset_file.h"
#include "io/mat_file.h"
#include "io/text_arrays.h"
#include "lpv/model_file.h"

namespace fs = std::filesystem;
using namespace snaprom;

namespace {
Eigen::MatrixXd ramp(Eigen::Index r, Eigen::Index c, double s) {
  Eigen::MatrixXd M(r, c);
  for (Eigen::Index j = 0; j < c; ++j)
    for (Eigen::Index i = 0; i < r; ++i) M(i, j) = std::sin(s + 0.3 * double(i) + 0.7 * double(j));
  return M;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: fuzz_make_seeds DIR\n";
    return 2;
  }
  const fs::path dir = argv[1];
  for (const char* h : {"mat", "csv", "npy", "dataset", "model"}) fs::create_directories(dir / h);
  {
    MatWriter w((dir / "mat" / "v5.mat").string());
    w.add("x", ramp(3, 4, 0.0));
    w.add("i", ramp(2, 2, 1.0), MatClass::int32);
    w.add("f", ramp(1, 3, 2.0), MatClass::single);
    w.addStruct("s", {{"a", ramp(2, 3, 3.0)}, {"b", ramp(1, 1, 4.0)}});
    w.close();
  }
  {
    MatWriter w((dir / "mat" / "v73.mat").string(), true);
    w.add("x", ramp(2, 3, 0.5));
    w.close();
  }
  std::ofstream(dir / "csv" / "header.csv") << "# comment\nt,u1,u2\n0,0.5,-1e-3\n0.1,0.25,2\n";
  std::ofstream(dir / "csv" / "space.csv") << "1 2 3\n4 5 6\n";
  std::ofstream(dir / "csv" / "semicolon.csv") << "\xEF\xBB\xBF"
                                                  "a;b\n1;2\n";
  writeNpy((dir / "npy" / "f8.npy").string(), ramp(3, 2, 0.0));
  {
    Dataset d;
    d.dt = 0.01;
    d.parameter_names = {"V"};
    for (int p = 0; p < 2; ++p) {
      GridPoint g;
      g.rho = Eigen::VectorXd::Constant(1, 10.0 + p);
      Trajectory t;
      t.name = "train";
      t.x = ramp(3, 6, p);
      t.u = ramp(1, 6, p + 1);
      t.y = ramp(1, 6, p + 2);
      g.runs.push_back(t);
      d.points.push_back(g);
    }
    d.points[1].model = LinearModel{ramp(3, 3, 5), ramp(3, 1, 6), {}, ramp(1, 3, 7), ramp(1, 1, 8), {}};
    writeDataset(d, (dir / "dataset" / "small.h5").string());
  }
  {
    LpvModel m;
    m.method = "iorom";
    m.dt = 0.01;
    Eigen::MatrixXd rho(2, 1);
    rho << 10.0, 11.0;
    m.grid = Grid(rho, {"V"});
    for (int p = 0; p < 2; ++p) {
      LocalModel l;
      l.F = 0.5 * ramp(2, 2, p);
      l.G = ramp(2, 1, p + 1);
      l.H = ramp(1, 2, p + 2);
      l.D = ramp(1, 1, p + 3);
      l.zbar = Eigen::VectorXd::Zero(2);
      l.ubar = Eigen::VectorXd::Zero(1);
      l.ybar = Eigen::VectorXd::Zero(1);
      m.points.push_back(l);
    }
    writeModelFile(m, (dir / "model" / "iorom.h5").string());
  }
  return 0;
}
