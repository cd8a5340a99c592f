// Importers (docs/design.md §2.4): MATLAB v5 / v7.3 (written here with matio), CSV and NPY (written here byte
// by byte), driven by JSON mappings; values must arrive unchanged in the Dataset, and mapping errors
// must name the mapping key, the file and the variable.
#include "io/importer.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "core/error.h"
#include "io/mat_file.h"
#include "io/snapshot_conventions.h"
#include "io/text_arrays.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

Eigen::MatrixXd gauss(Eigen::Index r, Eigen::Index c, std::uint64_t seed) {
  std::mt19937_64 g(seed);
  std::normal_distribution<double> n;
  Eigen::MatrixXd M(r, c);
  for (Eigen::Index j = 0; j < c; ++j)
    for (Eigen::Index i = 0; i < r; ++i) M(i, j) = n(g);
  return M;
}

template <typename F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "<no error>";
}

// NPY written independently of io/text_arrays (header by hand, as numpy.save does).
void writeNpyByHand(const std::string& path, const Eigen::MatrixXd& M, bool fortran, bool f4, int version) {
  std::string h = std::string("{'descr': '") + (f4 ? "<f4" : "<f8") +
                  "', 'fortran_order': " + (fortran ? "True" : "False") + ", 'shape': (" +
                  std::to_string(M.rows()) + ", " + std::to_string(M.cols()) + "), }";
  const std::size_t pre = version == 1 ? 10 : 12;
  while ((pre + h.size() + 1) % 64) h += ' ';
  h += '\n';
  std::ofstream out(path, std::ios::binary);
  out.write("\x93NUMPY", 6);
  out.put(static_cast<char>(version));
  out.put(0);
  const std::uint32_t n = static_cast<std::uint32_t>(h.size());
  out.put(static_cast<char>(n & 0xff));
  out.put(static_cast<char>((n >> 8) & 0xff));
  if (version != 1) {
    out.put(static_cast<char>((n >> 16) & 0xff));
    out.put(static_cast<char>((n >> 24) & 0xff));
  }
  out << h;
  for (Eigen::Index a = 0; a < (fortran ? M.cols() : M.rows()); ++a)
    for (Eigen::Index b = 0; b < (fortran ? M.rows() : M.cols()); ++b) {
      const double v = fortran ? M(b, a) : M(a, b);
      if (f4) {
        const float f = static_cast<float>(v);
        out.write(reinterpret_cast<const char*>(&f), 4);
      } else {
        out.write(reinterpret_cast<const char*>(&v), 8);
      }
    }
}

TEST(Npy, VersionsOrdersAndTypes) {
  test::TempDir tmp;
  const Eigen::MatrixXd M = gauss(5, 3, 1);
  for (int version : {1, 2})
    for (bool fortran : {false, true})
      for (bool f4 : {false, true}) {
        const std::string p = (tmp / "a.npy").string();
        writeNpyByHand(p, M, fortran, f4, version);
        const Eigen::MatrixXd R = readNpy(p);
        Eigen::MatrixXd expect = M;
        if (f4)
          expect = expect.unaryExpr([](double v) { return static_cast<double>(static_cast<float>(v)); });
        EXPECT_TRUE(test::matricesNearAbs(
            R, expect, 0.0,
            "npy v" + std::to_string(version) + (fortran ? " F" : " C") + (f4 ? " f4" : " f8")));
      }
  writeNpy((tmp / "b.npy").string(), M);
  EXPECT_EQ(readNpy((tmp / "b.npy").string()), M);
  { std::ofstream((tmp / "c.npy").string()) << "not numpy"; }
  EXPECT_NE(errorOf([&] { readNpy((tmp / "c.npy").string()); }).find("not a NumPy .npy file"),
            std::string::npos);
}

// Fuzzing finding (issue 20): a version-2 header declaring 2.4 GB in a 16-byte file allocated the
// header before reading it; now the length is checked against the file first.
TEST(Npy, HeaderLengthBeyondTheFileIsRefusedBeforeAllocating) {
  test::TempDir tmp;
  const std::string p = (tmp / "h.npy").string();
  {
    std::ofstream out(p, std::ios::binary);
    out.write("\x93NUMPY\x02\x00", 8);
    const unsigned char len[4] = {0x01, 0x00, 0x00, 0x93};  // 0x93000001 = 2466250753 bytes
    out.write(reinterpret_cast<const char*>(len), 4);
    out << "{'de";
  }
  const std::string e = errorOf([&] { readNpy(p); });
  EXPECT_NE(e.find("truncated NPY header: declares 2466250753 bytes, the file holds 4"), std::string::npos) << e;
}

TEST(Csv, HeaderDelimitersAndErrors) {
  test::TempDir tmp;
  const std::string a = (tmp / "a.csv").string(), b = (tmp / "b.txt").string(), c = (tmp / "c.csv").string();
  { std::ofstream(a) << "time,alpha,\"q\"\n0,1.5,-2e-3\n1,2.5,4\n"; }
  { std::ofstream(b) << "# comment\n1 2\t3\n\n4   5 6\n"; }
  { std::ofstream(c) << "1,2\n3,x\n"; }
  const CsvTable ta = readCsv(a);
  EXPECT_EQ(ta.header, (std::vector<std::string>{"time", "alpha", "q"}));
  EXPECT_EQ(ta.values.rows(), 2);
  EXPECT_EQ(ta.values(0, 2), -2e-3);
  const CsvTable tb = readCsv(b);
  EXPECT_TRUE(tb.header.empty());
  EXPECT_EQ(tb.values, (Eigen::MatrixXd(2, 3) << 1, 2, 3, 4, 5, 6).finished());
  EXPECT_NE(errorOf([&] { readCsv(c); }).find("line 2, field 2: 'x' is not a number"), std::string::npos);
}

// A generic simulator output: states in a .mat struct (n_x × T), inputs in CSV (T × n_u with a
// header), outputs as separate vectors of the struct (one 1 × T, one T × 1) and an NPY matrix.
struct Files {
  test::TempDir tmp;
  static constexpr Eigen::Index nx = 9, nu = 2, T = 40;
  Eigen::MatrixXd X[2], U[2], Y1[2], Y2[2], Ynpy[2];
  Files(bool v73) {
    for (int p = 0; p < 2; ++p) {
      X[p] = gauss(nx, T, 10 + p);
      U[p] = gauss(nu, T, 20 + p);
      Y1[p] = gauss(1, T, 30 + p);
      Y2[p] = gauss(1, T, 40 + p);
      Ynpy[p] = gauss(T, 2, 50 + p);
      const std::string s = std::to_string(p);
      MatWriter w((tmp / ("sim" + s + ".mat")).string(), v73);
      w.addStruct("out", {{"X", X[p]}, {"lift", Y1[p]}, {"drag", Y2[p].transpose()}});
      w.add("single_u", U[p].transpose(), MatClass::single);
      w.add("counts", Eigen::MatrixXd::Constant(1, T, 3.0), MatClass::int32);
      w.close();
      std::ofstream csv((tmp / ("u" + s + ".csv")).string());
      csv << "flap,aileron\n";
      csv.precision(17);
      for (Eigen::Index k = 0; k < T; ++k) csv << U[p](0, k) << "," << U[p](1, k) << "\n";
      writeNpyByHand((tmp / ("y" + s + ".npy")).string(), Ynpy[p], p == 1, false, 1);
    }
  }
  json mapping() const {
    json pts = json::array();
    for (int p = 0; p < 2; ++p) {
      const std::string s = std::to_string(p);
      pts.push_back(
          {{"id", "P" + s},
           {"rho", 10.0 + p},
           {"trim", {{"y", {1.0, 2.0}}}},
           {"runs",
            {{{"name", "train"},
              {"states", {{"file", "sim" + s + ".mat"}, {"variable", "out.X"}}},
              {"inputs", {{"file", "u" + s + ".csv"}}},
              {"outputs", {{"file", "sim" + s + ".mat"}, {"variables", {"out.lift", "out.drag"}}}}},
             {{"name", "npy"},
              {"role", "validation"},
              {"inputs", {{"file", "sim" + s + ".mat"}, {"variable", "single_u"}, {"orientation", "rows"}}},
              {"outputs", {{"file", "y" + s + ".npy"}}}}}}});
    }
    return {{"dt", 0.01},
            {"parameter_names", {"q"}},
            {"snapshot", {{"state_trim", "mean"}, {"output_lag", 1}}},
            {"points", pts}};
  }
};

void checkImport(bool v73) {
  Files f(v73);
  EXPECT_EQ(MatFile((f.tmp / "sim0.mat").string()).version(), v73 ? "v7.3" : "v5");
  const ImportResult r = importWithMapping(f.mapping(), f.tmp.path().string(), "test mapping");
  const Dataset& d = r.dataset;
  ASSERT_EQ(d.points.size(), 2u);
  EXPECT_EQ(d.nx(), f.nx);
  EXPECT_EQ(d.nu(), f.nu);
  EXPECT_EQ(d.ny(), 2);
  EXPECT_EQ(d.channels.inputs, (std::vector<std::string>{"flap", "aileron"}));  // CSV header
  EXPECT_EQ(d.channels.outputs, (std::vector<std::string>{"lift", "drag"}));    // variable names
  for (int p = 0; p < 2; ++p) {
    const auto& tr = d.points[p].runs[0];
    EXPECT_TRUE(test::matricesNearAbs(tr.x, f.X[p], 0.0, "x"));
    // CSV printed with 17 significant digits: exact round trip.
    EXPECT_TRUE(test::matricesNearAbs(tr.u, f.U[p], 0.0, "u from csv"));
    EXPECT_TRUE(test::matricesNearAbs(tr.y.row(0), f.Y1[p], 0.0, "y lift"));
    EXPECT_TRUE(test::matricesNearAbs(tr.y.row(1), f.Y2[p], 0.0, "y drag"));
    const auto& nr = d.points[p].runs[1];
    EXPECT_EQ(nr.role, RunRole::validation);
    EXPECT_EQ(nr.x.rows(), 0);
    const Eigen::MatrixXf Uf = f.U[p].cast<float>();
    EXPECT_TRUE(test::matricesNearAbs(nr.u, Uf.cast<double>(), 0.0, "u from single"));
    EXPECT_TRUE(test::matricesNearAbs(nr.y, f.Ynpy[p].transpose(), 0.0, "y from npy"));
    EXPECT_EQ(d.points[p].trim->y, Eigen::Vector2d(1.0, 2.0));
  }
  const SnapshotOptions o = snapshotOptionsFromAttributes(d);
  EXPECT_EQ(o.state_trim, TrimSource::mean);
  EXPECT_EQ(o.output_lag, 1);
  EXPECT_EQ(r.sources.size(), 6u);
}

TEST(Importer, MatV5CsvNpy) {
  checkImport(false);
}
TEST(Importer, MatV73CsvNpy) {
  checkImport(true);
}

TEST(Importer, MatIntegerClassesAndErrors) {
  Files f(false);
  const MatFile m((f.tmp / "sim0.mat").string());
  EXPECT_EQ(m.read("counts"), Eigen::MatrixXd::Constant(1, f.T, 3.0));
  EXPECT_NE(errorOf([&] { m.read("out.Y"); }).find("struct out has fields X, lift, drag"), std::string::npos);
  EXPECT_NE(errorOf([&] { m.read("nope"); }).find("variables: out, single_u, counts"), std::string::npos);
  const std::string notmat = (f.tmp / "u0.csv").string();
  EXPECT_NE(errorOf([&] { MatFile x(notmat); }).find("not a MATLAB .mat file"), std::string::npos);
}

// fuzz_mat finding: matio's Mat_VarRead allocates the size a variable's header declares without
// comparing it with the file. A 2e9 × 2e9 double matrix declared in a 200-byte v5 file must be refused
// as a corrupted file naming the file and the variable, before any allocation.
TEST(Importer, MatDeclaredSizeBeyondMemoryIsRefusedBeforeAllocating) {
  test::TempDir tmp;
  const std::string path = (tmp.path() / "huge.mat").string();
  {
    MatWriter w(path);
    w.add("x", Eigen::MatrixXd::Constant(3, 2, 1.0));
    w.close();
  }
  // v5 layout: 128-byte header, miMATRIX tag (8), array flags (8 + 8), dimensions tag (8), then the
  // int32 dimensions at byte 160.
  std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
  std::int32_t dims[2];
  f.seekg(160);
  f.read(reinterpret_cast<char*>(dims), sizeof dims);
  ASSERT_EQ(dims[0], 3);
  ASSERT_EQ(dims[1], 2);
  dims[0] = dims[1] = 2000000000;
  f.seekp(160);
  f.write(reinterpret_cast<const char*>(dims), sizeof dims);
  f.close();
  const MatFile m(path);
  const std::string e = errorOf([&] { m.read("x"); });
  EXPECT_NE(e.find(path), std::string::npos) << e;
  EXPECT_NE(e.find("variable 'x'"), std::string::npos) << e;
  EXPECT_NE(e.find("corrupted"), std::string::npos) << e;
}

TEST(Importer, MappingErrorsNameKeyFileAndVariable) {
  Files f(false);
  json m = f.mapping();
  m["points"][1]["runs"][0]["outputs"]["variables"][1] = "out.cX";
  std::string e = errorOf([&] { importWithMapping(m, f.tmp.path().string(), "map.json"); });
  EXPECT_NE(e.find("map.json: points[1].runs[0].outputs.variables[1]"), std::string::npos) << e;
  EXPECT_NE(e.find("sim1.mat"), std::string::npos) << e;
  EXPECT_NE(e.find("out.cX"), std::string::npos) << e;
  m = f.mapping();
  m["points"][0]["runs"][0]["inputs"]["orientation"] = "columns";
  e = errorOf([&] { importWithMapping(m, f.tmp.path().string(), "map.json"); });
  EXPECT_NE(e.find("points[0].runs[0].inputs: 2 samples"), std::string::npos) << e;
  m = f.mapping();
  m["points"][0]["runs"][0]["states"]["orientaton"] = "rows";
  e = errorOf([&] { importWithMapping(m, f.tmp.path().string(), "map.json"); });
  EXPECT_NE(e.find("unknown key 'orientaton'"), std::string::npos) << e;
  m = f.mapping();
  m["points"][0]["runs"][0]["states"]["file"] = "missing.mat";
  e = errorOf([&] { importWithMapping(m, f.tmp.path().string(), "map.json"); });
  EXPECT_NE(e.find("points[0].runs[0].states.file"), std::string::npos) << e;
  EXPECT_NE(e.find("no such file"), std::string::npos) << e;
  m = f.mapping();
  m["points"][1]["rho"] = 10.0;
  e = errorOf([&] { importWithMapping(m, f.tmp.path().string(), "map.json"); });
  EXPECT_NE(e.find("points/P1: rho = [10]: duplicate grid value"), std::string::npos) << e;
  m = f.mapping();
  m["snapshot"]["output_lag"] = 2;
  e = errorOf([&] { importWithMapping(m, f.tmp.path().string(), "map.json"); });
  EXPECT_NE(e.find("output_lag"), std::string::npos) << e;
}

// datasets/import-examples/generic_mat_csv.json must import once its files exist.
TEST(Importer, DocumentedExampleMappingImports) {
  const fs::path ex = test::sourceDir() / "datasets/import-examples/generic_mat_csv.json";
  ASSERT_TRUE(fs::exists(ex)) << ex;
  test::TempDir tmp;
  fs::copy_file(ex, tmp / "mapping.json");
  const Eigen::Index T = 25;
  for (const std::string s : {"20", "25"}) {
    MatWriter w((tmp / ("run_q" + s + ".mat")).string());
    w.addStruct("sim", {{"x", gauss(4, T, 1)}, {"lift", gauss(1, T, 2)}, {"moment", gauss(T, 1, 3)}});
    w.close();
    std::ofstream csv((tmp / ("inputs_q" + s + ".csv")).string());
    csv << "time,flap\n";
    for (Eigen::Index k = 0; k < T; ++k) csv << 0.01 * k << "," << std::sin(0.3 * k) << "\n";
  }
  const ImportResult r = importMappingFile((tmp / "mapping.json").string());
  EXPECT_EQ(r.dataset.points.size(), 2u);
  EXPECT_EQ(r.dataset.nu(), 1);  // column "flap" selected, "time" dropped
  EXPECT_EQ(r.dataset.ny(), 2);
  EXPECT_EQ(r.dataset.channels.inputs, std::vector<std::string>{"flap"});
  EXPECT_NE(r.summary().find("2 points"), std::string::npos) << r.summary();
}

}  // namespace
}  // namespace snaprom
