// Dataset files (docs/design.md §2.2, §13): exact round trip, time-major chunked layout, atomic writes and
// the validation rules of io/dataset_reader.h (each error names file, path, dimension and value).
#include "io/dataset_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/dataset_reader.h"
#include "io/detail/h5.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

namespace fs = std::filesystem;

Eigen::MatrixXd randomMatrix(Eigen::Index r, Eigen::Index c, std::mt19937_64& g) {
  std::normal_distribution<double> n;
  Eigen::MatrixXd M(r, c);
  for (Eigen::Index j = 0; j < c; ++j)
    for (Eigen::Index i = 0; i < r; ++i) M(i, j) = n(g);
  return M;
}

Trajectory run(const std::string& name, RunRole role, Eigen::Index T, Eigen::Index nx, Eigen::Index nu,
               Eigen::Index ny, std::mt19937_64& g) {
  Trajectory t;
  t.name = name;
  t.role = role;
  t.x = randomMatrix(nx, T, g);
  t.u = randomMatrix(nu, T, g);
  t.y = randomMatrix(ny, T, g);
  return t;
}

// 3 points (V = 30, 35, 40), n_x = 7, n_u = 2, n_y = 3, a trim, a model, an impulse run and a sweep.
Dataset sample(std::uint64_t seed = 7) {
  std::mt19937_64 g(seed);
  Dataset d;
  d.dt = 0.006;
  d.parameter_names = {"V"};
  d.channels.inputs = {"a", "b"};
  d.channels.outputs = {"cL", "cD", "bend"};
  d.attributes["created_by"] = "dataset_file_test";
  for (int i = 0; i < 3; ++i) {
    GridPoint p;
    p.id = "P00" + std::to_string(i);
    p.rho = Eigen::VectorXd::Constant(1, 30.0 + 5 * i);
    p.runs.push_back(run("train", RunRole::training, 50 + i, 7, 2, 3, g));
    Trajectory imp = run("imp1", RunRole::impulse, 20, 7, 2, 3, g);
    imp.channel = 1;
    imp.amplitude = 0.5;
    p.runs.push_back(imp);
    d.points.push_back(p);
  }
  d.points[1].trim = Trim{randomMatrix(7, 1, g), randomMatrix(2, 1, g), randomMatrix(3, 1, g)};
  d.points[1].attributes["note"] = "ünïcode ok";
  d.points[2].model = LinearModel{randomMatrix(7, 7, g), randomMatrix(7, 2, g), randomMatrix(7, 2, g),
                                  randomMatrix(3, 7, g), randomMatrix(3, 2, g), Eigen::MatrixXd()};
  Trajectory sw = run("ramp", RunRole::validation, 30, 7, 2, 3, g);
  sw.rho = Eigen::RowVectorXd::LinSpaced(30, 30.0, 40.0);
  d.sweeps.push_back(sw);
  return d;
}

void expectSameRun(const Trajectory& a, const Trajectory& b, const std::string& what) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.role, b.role) << what;
  EXPECT_EQ(a.channel, b.channel) << what;
  EXPECT_EQ(a.amplitude, b.amplitude) << what;
  // Stored as IEEE f64: bit-exact (tolerance 0).
  EXPECT_TRUE(test::matricesNearAbs(a.x, b.x, 0.0, what + "/x"));
  EXPECT_TRUE(test::matricesNearAbs(a.u, b.u, 0.0, what + "/u"));
  EXPECT_TRUE(test::matricesNearAbs(a.y, b.y, 0.0, what + "/y"));
  EXPECT_TRUE(test::matricesNearAbs(a.rho, b.rho, 0.0, what + "/rho"));
}

// Expects `f` to throw an InputError whose message contains every fragment.
template <typename F>
void expectError(F&& f, const std::vector<std::string>& fragments) {
  try {
    f();
    ADD_FAILURE() << "no exception; expected one containing '" << fragments.front() << "'";
  } catch (const InputError& e) {
    const std::string m = e.what();
    for (const auto& s : fragments)
      EXPECT_NE(m.find(s), std::string::npos) << "message: " << m << "\nmissing: " << s;
    EXPECT_EQ(m.find('\n'), std::string::npos) << "message must be one line: " << m;
  }
}

TEST(DatasetFile, RoundTripIsExact) {
  test::TempDir tmp;
  const Dataset d = sample();
  const std::string f = (tmp / "d.h5").string();
  writeDataset(d, f);
  const Dataset r = readDataset(f);
  EXPECT_EQ(r.dt, d.dt);
  EXPECT_EQ(r.parameter_names, d.parameter_names);
  EXPECT_EQ(r.channels.inputs, d.channels.inputs);
  EXPECT_EQ(r.channels.outputs, d.channels.outputs);
  EXPECT_TRUE(r.channels.states.empty());
  EXPECT_EQ(r.attributes, d.attributes);
  ASSERT_EQ(r.points.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(r.points[i].id, d.points[i].id);
    EXPECT_EQ(r.points[i].rho, d.points[i].rho);
    ASSERT_EQ(r.points[i].runs.size(), 2u);
    for (std::size_t k = 0; k < 2; ++k)
      expectSameRun(r.points[i].runs[k], d.points[i].runs[k], d.points[i].id);
  }
  EXPECT_EQ(r.points[1].attributes, d.points[1].attributes);
  ASSERT_TRUE(r.points[1].trim.has_value());
  EXPECT_EQ(r.points[1].trim->x, d.points[1].trim->x);
  EXPECT_EQ(r.points[1].trim->y, d.points[1].trim->y);
  EXPECT_FALSE(r.points[0].trim.has_value());
  ASSERT_TRUE(r.points[2].model.has_value());
  EXPECT_EQ(r.points[2].model->A, d.points[2].model->A);
  EXPECT_EQ(r.points[2].model->B, d.points[2].model->B);
  EXPECT_EQ(r.points[2].model->R, d.points[2].model->R);
  EXPECT_EQ(r.points[2].model->C, d.points[2].model->C);
  EXPECT_EQ(r.points[2].model->P.size(), 0);
  ASSERT_EQ(r.sweeps.size(), 1u);
  expectSameRun(r.sweeps[0], d.sweeps[0], "sweeps/ramp");
  EXPECT_EQ(r.grid().size(), 3);
}

TEST(DatasetFile, ReadOptionsSkipStatesAndSelectPoints) {
  test::TempDir tmp;
  const Dataset d = sample();
  const std::string f = (tmp / "d.h5").string();
  writeDataset(d, f);
  ReadOptions o;
  o.states = false;
  o.points = {"P002"};
  const Dataset r = readDataset(f, o);
  ASSERT_EQ(r.points.size(), 1u);
  EXPECT_EQ(r.points[0].id, "P002");
  EXPECT_EQ(r.points[0].runs[0].x.rows(), 0);
  EXPECT_EQ(r.points[0].runs[0].u, d.points[2].runs[0].u);
  o.points = {"P009"};
  expectError([&] { readDataset(f, o); }, {f, "points/P009", "no such grid point"});
}

TEST(DatasetFile, LayoutIsTimeMajorChunkedByTimeAndModelsNatural) {
  test::TempDir tmp;
  Dataset d = sample();
  // A run big enough to be chunked: 3000 samples × 7 states.
  std::mt19937_64 g(3);
  d.points[0].runs[0] = run("train", RunRole::training, 3000, 7, 2, 3, g);
  const std::string f = (tmp / "d.h5").string();
  WriteOptions w;
  w.chunk_rows = 100;
  writeDataset(d, f, w);
  const h5::File file = h5::File::open(f);
  const h5::DataSet x = file.root().dataset("points/P000/runs/train/x");
  EXPECT_EQ(x.shape(), (std::vector<hsize_t>{3000, 7}));
  h5::Handle pl(H5Dget_create_plist(x.id()), H5Pclose);
  ASSERT_EQ(H5Pget_layout(pl.id()), H5D_CHUNKED);
  hsize_t chunk[2] = {0, 0};
  H5Pget_chunk(pl.id(), 2, chunk);
  EXPECT_EQ(chunk[0], 100u);
  EXPECT_EQ(chunk[1], 7u);
  // Row k of the file is sample k: compare one hyperslab with the Eigen column.
  Eigen::MatrixXd block(7, 3);
  x.readRows(1234, 3, block);
  EXPECT_EQ(block, d.points[0].runs[0].x.middleCols(1234, 3));
  const h5::DataSet B = file.root().dataset("points/P002/model/B");
  EXPECT_EQ(B.shape(), (std::vector<hsize_t>{7, 2}));  // natural [rows, cols]
  EXPECT_EQ(file.root().stringAttribute("format"), "snaprom-dataset");
  EXPECT_EQ(file.root().intAttribute("version"), 1);
  EXPECT_EQ(file.root().group("points/P000/runs/imp1").intAttribute("channel"), 1);
  EXPECT_EQ(file.root().group("points/P000/runs/train").intAttribute("channel"), -1);
  EXPECT_EQ(file.root().group("points/P001/runs/imp1").stringAttribute("role"), "impulse");
}

TEST(DatasetFile, InterruptedWriteLeavesNoFileAndKeepsTheOldOne) {
  test::TempDir tmp;
  const std::string f = (tmp / "d.h5").string();
  WriteOptions w;
  int calls = 0;
  w.progress = [&](const std::string&, std::size_t done, std::size_t) {
    ++calls;
    if (done == 3) throw InputError("cancelled midway");
  };
  EXPECT_THROW(writeDataset(sample(), f, w), InputError);
  EXPECT_EQ(calls, 3);
  EXPECT_FALSE(fs::exists(f));
  for (const auto& e : fs::directory_iterator(tmp.path())) ADD_FAILURE() << "left behind: " << e.path();
  // An existing file survives an interrupted overwrite unchanged.
  writeDataset(sample(1), f);
  const auto before = fs::file_size(f);
  EXPECT_THROW(writeDataset(sample(2), f, w), InputError);
  EXPECT_EQ(fs::file_size(f), before);
  EXPECT_EQ(readDataset(f).points[0].runs[0].x, sample(1).points[0].runs[0].x);
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(tmp.path())) files += e.is_regular_file();
  EXPECT_EQ(files, 1u);
}

TEST(DatasetFile, OutputPathChecks) {
  test::TempDir tmp;
  const std::string in = (tmp / "in.h5").string();
  writeDataset(sample(), in);
  expectError([&] { checkOutputPath((tmp / "./in.h5").string(), {in}); }, {"output path is the input file"});
  fs::create_symlink(in, tmp / "link.h5");
  expectError([&] { checkOutputPath((tmp / "link.h5").string(), {in}); }, {"output path is the input file"});
  expectError([&] { checkOutputPath((tmp / "missing/out.h5").string()); },
              {"missing/out.h5", "does not exist"});
  expectError([&] { writeDataset(sample(), (tmp / "missing/out.h5").string()); }, {"output folder"});
  WriteOptions w;
  w.inputs = {in};
  expectError([&] { writeDataset(sample(), in, w); }, {"output path is the input file"});
  EXPECT_NO_THROW(checkOutputPath((tmp / "out.h5").string(), {in}));
}

// --------------------------------------------------------------------------- bad files on read

struct BadFile {
  test::TempDir tmp;
  std::string path = (tmp / "bad.h5").string();
  void write(const Dataset& d) {
    WriteOptions w;
    w.check_data = false;
    writeDataset(d, path, w);
  }
};

TEST(DatasetValidation, NotHdf5AndTruncated) {
  BadFile b;
  { std::ofstream(b.path) << "x,y\n1,2\n"; }
  expectError([&] { readDataset(b.path); }, {b.path, "not an HDF5 file"});
  b.write(sample());
  const auto size = fs::file_size(b.path);
  fs::resize_file(b.path, size / 2);
  expectError([&] { readDataset(b.path); }, {b.path, "truncated"});
  expectError([&] { readDataset((b.tmp / "none.h5").string()); }, {"none.h5", "no such file"});
}

TEST(DatasetValidation, NanAndInfWithLocation) {
  BadFile b;
  Dataset d = sample();
  d.points[1].runs[0].x(3, 17) = std::nan("");
  b.write(d);
  expectError([&] { readDataset(b.path); },
              {b.path, "points/P001/runs/train/x", "NaN at sample 17, column 3"});
  // The streaming reader finds it too, and validateDataset refuses to write it.
  const DatasetReader r(b.path);
  expectError([&] { r.checkFinite(256); }, {"points/P001/runs/train/x", "NaN at sample 17, column 3"});
  expectError([&] { writeDataset(d, (b.tmp / "x.h5").string()); },
              {"points/P001/runs/train/x", "NaN at sample 17"});
  d = sample();
  d.points[0].runs[1].y(2, 5) = -std::numeric_limits<double>::infinity();
  b.write(d);
  expectError([&] { readDataset(b.path); }, {"points/P000/runs/imp1/y", "-Inf at sample 5, column 2"});
}

TEST(DatasetValidation, WrongColumnsAgainstChannels) {
  BadFile b;
  Dataset d = sample();
  std::mt19937_64 g(1);
  d.points[2].runs[0].u = randomMatrix(3, d.points[2].runs[0].u.cols(), g);
  b.write(d);
  expectError([&] { readDataset(b.path); },
              {b.path, "points/P002/runs/train/u: 3 columns", "expected 2 (n_u from channels/inputs)"});
  // Inconsistent n_u across points without channel names: the reference is the first array.
  d.channels.inputs.clear();
  b.write(d);
  expectError([&] { readDataset(b.path); },
              {"points/P002/runs/train/u: 3 columns", "expected 2 (n_u from points/P000/runs/train/u)"});
}

TEST(DatasetValidation, GridOrderAndDuplicates) {
  BadFile b;
  Dataset d = sample();
  std::swap(d.points[0].rho, d.points[1].rho);
  b.write(d);
  expectError([&] { readDataset(b.path); },
              {"points/P001", "grid not sorted", "rho = [30]", "points/P000 rho = [35]"});
  d = sample();
  d.points[2].rho = d.points[1].rho;
  b.write(d);
  expectError([&] { readDataset(b.path); }, {"points/P002", "duplicate grid value rho = [35]"});
  expectError([&] { validateDataset(d); }, {"points/P002", "duplicate grid value"});
}

TEST(DatasetValidation, EmptyRunAndUnequalSamples) {
  BadFile b;
  Dataset d = sample();
  d.points[0].runs[1].x.resize(7, 0);
  d.points[0].runs[1].u.resize(2, 0);
  d.points[0].runs[1].y.resize(3, 0);
  b.write(d);
  expectError([&] { readDataset(b.path); }, {"points/P000/runs/imp1", "empty run: 0 samples"});
  d = sample();
  d.points[0].runs[0].y.conservativeResize(3, 49);
  b.write(d);
  expectError([&] { readDataset(b.path); }, {"points/P000/runs/train/y", "49 samples", "expected 50"});
}

TEST(DatasetValidation, MissingDatasetWrongRankAndFormat) {
  BadFile b;
  b.write(sample());
  {
    // Wrong rank: replace u of P001/train by a vector; missing model/C.
    h5::silenceErrors();
    h5::Handle f(H5Fopen(b.path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
    ASSERT_TRUE(f.valid());
    H5Ldelete(f.id(), "/points/P001/runs/train/u", H5P_DEFAULT);
    H5Ldelete(f.id(), "/points/P002/model/C", H5P_DEFAULT);
  }
  {
    h5::Handle fh(H5Fopen(b.path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
    const hsize_t n = 51;
    h5::Handle sp(H5Screate_simple(1, &n, nullptr), H5Sclose);
    std::vector<double> v(n, 0.0);
    h5::Handle ds(H5Dcreate2(fh.id(), "/points/P001/runs/train/u", H5T_IEEE_F64LE, sp.id(), H5P_DEFAULT,
                             H5P_DEFAULT, H5P_DEFAULT),
                  H5Dclose);
    H5Dwrite(ds.id(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  }
  expectError([&] { readDataset(b.path); }, {"points/P001/runs/train/u", "rank 1, expected 2 ([T+1, n_u]"});
  b.write(sample());
  {
    h5::Handle fh(H5Fopen(b.path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
    H5Ldelete(fh.id(), "/points/P002/model/C", H5P_DEFAULT);
  }
  expectError([&] { readDataset(b.path); }, {"points/P002/model/C", "missing dataset"});
  b.write(sample());
  {
    h5::Handle fh(H5Fopen(b.path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
    H5Adelete(fh.id(), "dt");
  }
  expectError([&] { readDataset(b.path); }, {"missing attribute 'dt'"});
  // A model file is not a dataset.
  {
    h5::File f = h5::File::create(b.path);
    f.root().setAttribute("format", "snaprom-model");
  }
  expectError([&] { readDataset(b.path); }, {"format = \"snaprom-model\", expected \"snaprom-dataset\""});
}

TEST(H5, StringAttributesFixedAndVariableLength) {
  test::TempDir tmp;
  const std::string p = (tmp / "s.h5").string();
  {
    h5::File f = h5::File::create(p);
    const h5::Group g = f.root().createGroup("a/b");
    g.setAttribute("v", std::string("variable"));
    g.setAttribute("list", std::vector<std::string>{"x", "yy", ""});
    g.setAttribute("d", std::vector<double>{1.5, 2.5});
    g.setAttribute("i", 42);
    // A MATLAB-style fixed-length, space-padded string attribute.
    h5::Handle t(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(t.id(), 8);
    H5Tset_strpad(t.id(), H5T_STR_SPACEPAD);
    h5::Handle sp(H5Screate(H5S_SCALAR), H5Sclose);
    h5::Handle a(H5Acreate2(g.id(), "fixed", t.id(), sp.id(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    H5Awrite(a.id(), t.id(), "abc     ");
    g.writeStrings("names", {"alpha", "β"});
    f.close();
  }
  const h5::File f = h5::File::open(p);
  const h5::Group g = f.root().group("a/b");
  EXPECT_EQ(g.stringAttribute("v"), "variable");
  EXPECT_EQ(g.stringsAttribute("list"), (std::vector<std::string>{"x", "yy", ""}));
  EXPECT_EQ(g.doublesAttribute("d"), (std::vector<double>{1.5, 2.5}));
  EXPECT_EQ(g.intAttribute("i"), 42);
  EXPECT_EQ(g.stringAttribute("fixed"), "abc");
  EXPECT_EQ(g.dataset("names").readStrings(), (std::vector<std::string>{"alpha", "β"}));
  EXPECT_TRUE(f.root().exists("a/b/names"));
  EXPECT_FALSE(f.root().exists("a/c/names"));
  EXPECT_EQ(f.root().children(), (std::vector<std::string>{"a"}));
  expectError([&] { g.doubleAttribute("nope"); }, {p, "a/b", "missing attribute 'nope'"});
  expectError([&] { f.root().dataset("a/zz"); }, {"a/zz", "missing dataset"});
}

TEST(H5, ReadMatrixChecksShapeAndValues) {
  test::TempDir tmp;
  const std::string p = (tmp / "m.h5").string();
  Eigen::MatrixXd F = Eigen::MatrixXd::Random(3, 4);
  {
    h5::File f = h5::File::create(p);
    const h5::Group g = f.root().createGroup("points/P000");
    g.writeMatrix("F", F, h5::Layout::natural);
    F(2, 1) = std::nan("");
    g.writeMatrix("bad", F, h5::Layout::natural);
    g.writeMatrix("x", F, h5::Layout::time_major);  // file [4, 3]
  }
  const h5::Group g = h5::File::open(p).root().group("points/P000");
  F(2, 1) = 0.0;
  EXPECT_EQ(g.readMatrix("F", h5::Layout::natural, 3, 4).rows(), 3);
  expectError([&] { g.readMatrix("F", h5::Layout::natural, 3, 3, "F is [n_z, n_z]"); },
              {"points/P000/F", "shape [3, 4], expected [3, 3] (F is [n_z, n_z])"});
  expectError([&] { g.readMatrix("bad", h5::Layout::natural); },
              {"points/P000/bad", "NaN at row 2, column 1"});
  expectError([&] { g.readMatrix("x", h5::Layout::time_major, -1, 3); },
              {"points/P000/x", "NaN at sample 1, column 2"});
}

}  // namespace
}  // namespace snaprom
