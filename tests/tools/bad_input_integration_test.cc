// Bad-input matrix through the CLI (docs/design.md §13): every case exits with code 2, prints one line naming
// the file, the dataset path / mapping key, the dimension and the value, and leaves no partial output
// (no output file, no `*.tmp.*` file) and the inputs untouched.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <set>

#include "core/error.h"
#include "io/dataset_file.h"
#include "io/detail/h5.h"
#include "io/mat_file.h"
#include "linalg/gaussian_sketch.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

namespace fs = std::filesystem;

// The library's seeded Gaussian draws (linalg/gaussian_sketch.h); the values only need to be generic.
Eigen::MatrixXd gauss(Eigen::Index r, Eigen::Index c, std::uint64_t seed) {
  return gaussianMatrix(r, c, seed);
}

Dataset sample() {
  Dataset d;
  d.dt = 0.01;
  d.parameter_names = {"V"};
  d.channels.inputs = {"a", "b"};
  for (int i = 0; i < 3; ++i) {
    GridPoint p;
    p.rho = Eigen::VectorXd::Constant(1, 30.0 + i);
    Trajectory t;
    t.name = "train";
    t.x = gauss(6, 40, 1 + i);
    t.u = gauss(2, 40, 10 + i);
    t.y = gauss(1, 40, 20 + i);
    p.runs.push_back(t);
    d.points.push_back(p);
  }
  d.points[2].model = LinearModel{gauss(6, 6, 5), gauss(6, 2, 6), {}, gauss(1, 6, 7), gauss(1, 2, 8), {}};
  return d;
}

class BadInput : public ::testing::Test {
 protected:
  test::TempDir tmp;
  std::string path(const std::string& n) const { return (tmp / n).string(); }
  void writeUnchecked(const Dataset& d, const std::string& name) const {
    WriteOptions w;
    w.check_data = false;
    writeDataset(d, path(name), w);
  }
  // Runs the CLI and checks exit code 2, a single line on stderr with every fragment, and that no
  // file appeared in the folder.
  void expectBad(const std::string& args, const std::vector<std::string>& fragments) {
    if (test::cliPath().empty()) GTEST_SKIP() << "snaprom CLI not built";
    std::set<std::string> before;
    for (const auto& e : fs::directory_iterator(tmp.path())) before.insert(e.path().filename().string());
    const auto r = test::runCli(args, tmp.path());
    EXPECT_EQ(r.exit_code, 2) << args << "\nstderr: " << r.err;
    ASSERT_FALSE(r.err.empty()) << args;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "not one line: " << r.err;
    for (const auto& f : fragments)
      EXPECT_NE(r.err.find(f), std::string::npos) << "stderr: " << r.err << "missing: " << f;
    for (const auto& e : fs::directory_iterator(tmp.path()))
      EXPECT_TRUE(before.count(e.path().filename().string()))
          << "left behind: " << e.path() << " by " << args;
  }
  // A .mat + CSV pair and a mapping for the import cases.
  std::string writeMapping(const std::string& name, const nlohmann::json& m) const {
    std::ofstream(path(name)) << m.dump(2);
    return path(name);
  }
  nlohmann::json importFiles() const {
    nlohmann::json pts = nlohmann::json::array();
    for (int p = 0; p < 2; ++p) {
      const std::string s = std::to_string(p);
      MatWriter w(path("sim" + s + ".mat"));
      w.addStruct("out", {{"X", gauss(5, 30, p)}, {"cL", gauss(1, 30, 3 + p)}, {"cD", gauss(30, 1, 5 + p)}});
      w.close();
      std::ofstream csv(path("u" + s + ".csv"));
      for (int k = 0; k < 30; ++k) csv << 0.1 * k << ", " << (k == 4 && p == 1 ? "inf" : "0.5") << "\n";
      pts.push_back({{"id", "P" + s},
                     {"rho", 10 + p},
                     {"runs",
                      {{{"name", "train"},
                        {"states", {{"file", "sim" + s + ".mat"}, {"variable", "out.X"}}},
                        {"inputs", {{"file", "u" + s + ".csv"}}},
                        {"outputs", {{"file", "sim" + s + ".mat"}, {"variables", {"out.cL", "out.cD"}}}}}}}});
    }
    return {{"dt", 0.01}, {"points", pts}};
  }
};

TEST_F(BadInput, NotAnHdf5File) {
  std::ofstream(path("notes.h5")) << "plain text\n";
  expectBad("info notes.h5", {"notes.h5", "not an HDF5 file"});
}

TEST_F(BadInput, TruncatedFile) {
  writeDataset(sample(), path("t.h5"));
  fs::resize_file(path("t.h5"), fs::file_size(path("t.h5")) / 3);
  expectBad("info t.h5", {"t.h5", "truncated"});
}

TEST_F(BadInput, MissingDataset) {
  writeDataset(sample(), path("m.h5"));
  {
    h5::silenceErrors();
    h5::Handle f(H5Fopen(path("m.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
    H5Ldelete(f.id(), "/points/P002/model/C", H5P_DEFAULT);
  }
  expectBad("info m.h5", {"m.h5", "points/P002/model/C", "missing dataset"});
}

TEST_F(BadInput, WrongRank) {
  writeDataset(sample(), path("r.h5"));
  {
    h5::Handle f(H5Fopen(path("r.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
    H5Ldelete(f.id(), "/points/P001/runs/train/y", H5P_DEFAULT);
    const hsize_t n = 40;
    h5::Handle sp(H5Screate_simple(1, &n, nullptr), H5Sclose);
    h5::Handle d(H5Dcreate2(f.id(), "/points/P001/runs/train/y", H5T_IEEE_F64LE, sp.id(), H5P_DEFAULT,
                            H5P_DEFAULT, H5P_DEFAULT),
                 H5Dclose);
  }
  expectBad("info r.h5", {"r.h5", "points/P001/runs/train/y", "rank 1, expected 2 ([T+1, n_y]"});
}

TEST_F(BadInput, WrongShapeAgainstChannelNames) {
  Dataset d = sample();
  d.points[1].runs[0].u = gauss(3, 40, 99);
  writeUnchecked(d, "s.h5");
  expectBad("info s.h5",
            {"s.h5", "points/P001/runs/train/u: 3 columns", "expected 2 (n_u from channels/inputs)"});
}

TEST_F(BadInput, InconsistentInputCountAcrossPoints) {
  Dataset d = sample();
  d.channels.inputs.clear();
  d.points[2].runs[0].u = gauss(5, 40, 98);
  writeUnchecked(d, "n.h5");
  expectBad("info n.h5",
            {"points/P002/runs/train/u: 5 columns", "expected 2 (n_u from points/P000/runs/train/u)"});
}

TEST_F(BadInput, NanWithLocation) {
  Dataset d = sample();
  d.points[0].runs[0].x(3, 17) = std::nan("");
  writeUnchecked(d, "nan.h5");
  expectBad("info nan.h5", {"nan.h5", "points/P000/runs/train/x", "NaN at sample 17, column 3"});
}

TEST_F(BadInput, InfInImportedCsvWithLocation) {
  const std::string m = writeMapping("map.json", importFiles());
  expectBad("-q import --mapping map.json -o out.h5",
            {"map.json", "points/P1/runs/train/u", "+Inf at sample 4, column 1"});
}

TEST_F(BadInput, UnsortedGrid) {
  Dataset d = sample();
  std::swap(d.points[0].rho, d.points[2].rho);
  writeUnchecked(d, "u.h5");
  expectBad("info u.h5", {"u.h5", "points/P001", "grid not sorted", "rho = [31]", "points/P000 rho = [32]"});
}

TEST_F(BadInput, DuplicateGridValueInMapping) {
  nlohmann::json m = importFiles();
  m["points"][1]["rho"] = 10;
  m["points"][1]["runs"][0]["inputs"]["file"] = "u0.csv";
  writeMapping("dup.json", m);
  expectBad("-q import --mapping dup.json -o out.h5",
            {"dup.json", "points/P1", "rho = [10]", "duplicate grid value"});
}

TEST_F(BadInput, EmptyRun) {
  Dataset d = sample();
  d.points[1].runs[0].x.resize(6, 0);
  d.points[1].runs[0].u.resize(2, 0);
  d.points[1].runs[0].y.resize(1, 0);
  writeUnchecked(d, "e.h5");
  expectBad("info e.h5", {"e.h5", "points/P001/runs/train", "empty run: 0 samples"});
}

TEST_F(BadInput, MappingNamesMissingVariable) {
  nlohmann::json m = importFiles();
  m["points"][0]["runs"][0]["outputs"]["variables"][1] = "out.cX";
  writeMapping("mv.json", m);
  expectBad("-q import --mapping mv.json -o out.h5",
            {"mv.json", "points[0].runs[0].outputs.variables[1]", "sim0.mat", "out.cX",
             "struct out has fields X, cL, cD"});
}

TEST_F(BadInput, OutputInMissingFolder) {
  nlohmann::json m = importFiles();
  m["points"][1]["runs"][0]["inputs"]["file"] = "u0.csv";
  writeMapping("ok.json", m);
  expectBad("-q import --mapping ok.json -o nofolder/out.h5",
            {"nofolder/out.h5", "output folder", "does not exist"});
}

TEST_F(BadInput, OutputPathEqualsInput) {
  nlohmann::json m = importFiles();
  m["points"][1]["runs"][0]["inputs"]["file"] = "u0.csv";
  writeMapping("ok.json", m);
  const auto size = fs::file_size(path("sim1.mat"));
  expectBad("-q import --mapping ok.json -o ./sim1.mat", {"sim1.mat", "output path is the input file"});
  EXPECT_EQ(fs::file_size(path("sim1.mat")), size);
  expectBad("-q import --mapping ok.json -o ok.json", {"ok.json", "output path is the input file"});
}

TEST_F(BadInput, NotADatasetAndBadMappingJson) {
  {
    h5::File f = h5::File::create(path("model.h5"));
    f.root().setAttribute("format", "snaprom-model");
  }
  // info reads a file marked as a model as a model file: a broken one names what is missing.
  expectBad("info model.h5", {"model.h5", "missing attribute 'version'"});
  {
    h5::File f = h5::File::create(path("other.h5"));
    f.root().setAttribute("format", "something-else");
  }
  expectBad("info other.h5", {"other.h5", "format = \"something-else\", expected \"snaprom-dataset\""});
  std::ofstream(path("broken.json")) << "{\"dt\": 0.01, \"points\": [";
  expectBad("-q import --mapping broken.json -o out.h5", {"broken.json", "invalid JSON"});
  expectBad("-q import --preset flexwing /nonexistent/folder -o out.h5",
            {"/nonexistent/folder", "no such folder"});
  expectBad("-q import --preset nope . -o out.h5", {"preset = nope", "unknown preset"});
}

// Interrupted write at library level: a writer that throws midway leaves neither the output nor a
// temporary file, and an existing output survives unchanged.
TEST_F(BadInput, InterruptedWriteLeavesNothing) {
  const std::string out = path("int.h5");
  writeDataset(sample(), out);
  const auto size = fs::file_size(out);
  Dataset d = sample();
  d.points[0].runs[0].x *= 2.0;
  WriteOptions w;
  w.progress = [](const std::string&, std::size_t done, std::size_t) {
    if (done == 4) throw InputError("interrupted");
  };
  EXPECT_THROW(writeDataset(d, out, w), InputError);
  EXPECT_THROW(writeDataset(d, path("fresh.h5"), w), InputError);
  EXPECT_FALSE(fs::exists(path("fresh.h5")));
  EXPECT_EQ(fs::file_size(out), size);
  EXPECT_EQ(readDataset(out).points[0].runs[0].x, sample().points[0].runs[0].x);
  for (const auto& e : fs::directory_iterator(tmp.path()))
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
}

TEST_F(BadInput, GoodImportThenInfoJson) {
  if (test::cliPath().empty()) GTEST_SKIP() << "snaprom CLI not built";
  nlohmann::json m = importFiles();
  m["points"][1]["runs"][0]["inputs"]["file"] = "u0.csv";
  writeMapping("ok.json", m);
  auto r = test::runCli("-q import --mapping ok.json -o good.h5", tmp.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = test::runCli("--json info good.h5 --singular-values 3", tmp.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["n_points"], 2);
  EXPECT_EQ(j["n_x"], 5);
  EXPECT_EQ(j["n_u"], 2);
  EXPECT_EQ(j["n_y"], 2);
  EXPECT_EQ(j["nan_check"], "passed");
  EXPECT_EQ(j["points"][0]["runs"][0]["samples"], 30);
  EXPECT_EQ(j["singular_values"]["P0"]["values"].size(), 3u);
  EXPECT_EQ(j["channels"]["outputs"], (std::vector<std::string>{"cL", "cD"}));
}

}  // namespace
}  // namespace snaprom
