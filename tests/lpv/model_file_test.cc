// Model files (docs/design.md §2.3): round trip of every field, h5py-independent structure checks through the
// io/detail/h5.h layer, validation errors that name file / object / dimension / value, atomic writes.
#include "lpv/model_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "io/detail/h5.h"
#include "lpv/model_export.h"
#include "lpv_test_models.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

LpvModel sampleModel(bool algebraic = true) {
  const auto sys = test::makeAffineSystem(6, 2, 3, 21, algebraic);
  LpvModel m = test::gridModel(sys, {20, 30, 40}, algebraic);
  m.method = "bmd";
  m.options_json = R"({"order": 6, "gramian": "impulse"})";
  m.interpolation = Interpolation::monotone_cubic;
  m.out_of_grid = OutOfGrid::clamp;
  m.point_ids = {"V20", "V30", "V40"};
  for (std::size_t j = 0; j < m.points.size(); ++j) {
    m.points[j].hsv = Eigen::VectorXd::LinSpaced(4, 3.0, 0.5);
    m.points[j].diagnostics["spectral_radius"] = 0.9 + 0.01 * j;
  }
  return m;
}

void expectSame(const LpvModel& a, const LpvModel& b) {
  ASSERT_EQ(a.points.size(), b.points.size());
  EXPECT_EQ(a.method, b.method);
  EXPECT_EQ(a.dt, b.dt);
  EXPECT_EQ(a.interpolation, b.interpolation);
  EXPECT_EQ(a.out_of_grid, b.out_of_grid);
  EXPECT_EQ(a.options_json, b.options_json);
  EXPECT_EQ(a.algebraic(), b.algebraic());
  EXPECT_TRUE(test::matricesNear(a.grid.points(), b.grid.points(), 0.0, "grid"));
  EXPECT_EQ(a.grid.parameterNames(), b.grid.parameterNames());
  EXPECT_TRUE(test::matricesNear(a.V, b.V, 0.0, "V"));
  for (std::size_t j = 0; j < a.points.size(); ++j) {
    const auto &p = a.points[j], &q = b.points[j];
    EXPECT_EQ(a.pointId(j), b.pointId(j));
    // Bit-exact: doubles are stored as IEEE doubles.
    for (auto [x, y, n] : {std::tuple{&p.F, &q.F, "F"},
                           {&p.G, &q.G, "G"},
                           {&p.L, &q.L, "L"},
                           {&p.H, &q.H, "H"},
                           {&p.D, &q.D, "D"},
                           {&p.P, &q.P, "P"},
                           {&p.W, &q.W, "W"}})
      EXPECT_TRUE(test::matricesNear(*x, *y, 0.0, n));
    for (auto [x, y, n] : {std::tuple{&p.zbar, &q.zbar, "zbar"},
                           {&p.ubar, &q.ubar, "ubar"},
                           {&p.ybar, &q.ybar, "ybar"},
                           {&p.xbar, &q.xbar, "xbar"},
                           {&p.hsv, &q.hsv, "hsv"}})
      EXPECT_TRUE(test::matricesNear(*x, *y, 0.0, n));
    EXPECT_EQ(p.diagnostics, q.diagnostics);
  }
}

TEST(ModelFile, RoundTripAllFields) {
  test::TempDir tmp;
  const LpvModel m = sampleModel();
  writeModelFile(m, (tmp / "m.h5").string());
  const LpvModel r = readModelFile((tmp / "m.h5").string());
  expectSame(m, r);
  // No temporary file left behind.
  int n = 0;
  for (auto& e : std::filesystem::directory_iterator(tmp.path())) n += e.is_regular_file();
  EXPECT_EQ(n, 1);
}

TEST(ModelFile, NonAlgebraicAndNoBasis) {
  test::TempDir tmp;
  LpvModel m = sampleModel(false);
  ModelWriteOptions o;
  o.write_basis = false;
  o.write_test_spaces = false;
  writeModelFile(m, (tmp / "m.h5").string(), o);
  const LpvModel r = readModelFile((tmp / "m.h5").string());
  EXPECT_FALSE(r.algebraic());
  EXPECT_FALSE(r.hasBasis());
  EXPECT_EQ(r.points[0].W.size(), 0);
  EXPECT_EQ(r.points[0].xbar.size(), 6);
  // L and P are on disk (as zeros) even without algebraic terms.
  const h5::File f = h5::File::open((tmp / "m.h5").string());
  EXPECT_TRUE(f.root().exists("points/V20/L"));
  EXPECT_EQ(f.root().dataset("points/V20/L").read(h5::Layout::natural).norm(), 0.0);
}

TEST(ModelFile, NaturalShapesOnDisk) {
  test::TempDir tmp;
  const LpvModel m = sampleModel();
  writeModelFile(m, (tmp / "m.h5").string());
  const h5::File f = h5::File::open((tmp / "m.h5").string());
  const auto root = f.root();
  EXPECT_EQ(root.stringAttribute("format"), "snaprom-model");
  EXPECT_EQ(root.intAttribute("version"), 1);
  EXPECT_EQ(root.intAttribute("order"), 6);
  EXPECT_EQ(root.dataset("grid/rho").shape(), (std::vector<hsize_t>{3, 1}));
  EXPECT_EQ(root.dataset("basis/V").shape(), (std::vector<hsize_t>{6, 6}));
  EXPECT_EQ(root.dataset("points/V30/G").shape(), (std::vector<hsize_t>{6, 2}));
  EXPECT_EQ(root.dataset("points/V30/H").shape(), (std::vector<hsize_t>{3, 6}));
  EXPECT_EQ(root.dataset("points/V30/zbar").shape(), (std::vector<hsize_t>{6}));
  EXPECT_EQ(root.dataset("points/V30/hsv").shape(), (std::vector<hsize_t>{4}));
}

// An aDMDc bank as `snaprom fit` writes it: the members under /points and their arrays under /bank.
ModelFileContent admdcBank() {
  ModelFileContent c;
  c.lpv = sampleModel();
  c.lpv.method = "admdc";
  for (Eigen::Index j = 0; j < 3; ++j) {
    ModelBankEntry e;
    e.rho = c.lpv.grid.point(j);
    e.arrays["Uhat"] = c.lpv.V;
    e.arrays["Atilde"] = c.lpv.points[j].F;
    e.arrays["xbar"] = c.lpv.points[j].xbar;
    e.attributes["truncation_rank"] = 16;
    c.bank.push_back(e);
  }
  return c;
}

TEST(ModelFile, BankRoundTrip) {
  test::TempDir tmp;
  const ModelFileContent c = admdcBank();
  writeModelFile(c, (tmp / "b.h5").string());
  const ModelFileContent r = readModelFileContent((tmp / "b.h5").string());
  ASSERT_EQ(r.bank.size(), 3u);
  EXPECT_EQ(r.bank[1].id, "P001");
  EXPECT_TRUE(test::matricesNear(r.bank[2].arrays.at("Atilde"), c.lpv.points[2].F, 0.0, "Atilde"));
  EXPECT_EQ(r.bank[2].arrays.at("xbar").cols(), 1);
  EXPECT_EQ(r.bank[0].attributes.at("truncation_rank"), 16);
  // Bank only: readModelFile refuses with a clear message.
  ModelFileContent only;
  only.lpv.method = "admdc";
  only.lpv.grid = c.lpv.grid;
  only.order = 6;
  only.bank = c.bank;
  writeModelFile(only, (tmp / "o.h5").string());
  try {
    readModelFile((tmp / "o.h5").string());
    ADD_FAILURE() << "expected FileError";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("bank"), std::string::npos) << e.what();
  }
}

std::string errorOf(const std::string& path) {
  try {
    readModelFile(path);
  } catch (const FileError& e) {
    return e.what();
  }
  return "";
}

// The root attribute `kind` says whether the local models may be interpolated; files written before
// it are classified by /bank and the method, a contradicting or unknown kind is a FileError.
TEST(ModelFile, KindAttributeAndFilesWithoutIt) {
  test::TempDir tmp;
  const std::string lpv = (tmp / "m.h5").string(), bank = (tmp / "b.h5").string();
  writeModelFile(sampleModel(), lpv);
  const ModelFileContent b = admdcBank();
  writeModelFile(b, bank);
  EXPECT_EQ(h5::File::open(lpv).root().stringAttribute("kind"), "lpv");
  EXPECT_EQ(h5::File::open(bank).root().stringAttribute("kind"), "bank");
  EXPECT_FALSE(readModelFileContent(lpv).isBank());
  EXPECT_TRUE(readModelFileContent(bank).isBank());
  auto setKind = [](const std::string& path, const char* kind) {
    hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    hid_t r = H5Gopen2(f, "/", H5P_DEFAULT);
    H5Adelete(r, "kind");
    if (kind) {  // a variable-length UTF-8 string, as h5py and io/detail/h5.h write them
      hid_t t = H5Tcopy(H5T_C_S1);
      H5Tset_size(t, H5T_VARIABLE);
      H5Tset_cset(t, H5T_CSET_UTF8);
      hid_t sp = H5Screate(H5S_SCALAR);
      hid_t a = H5Acreate2(r, "kind", t, sp, H5P_DEFAULT, H5P_DEFAULT);
      H5Awrite(a, t, &kind);
      H5Aclose(a);
      H5Sclose(sp);
      H5Tclose(t);
    }
    H5Gclose(r);
    H5Fclose(f);
  };
  // Old files: no attribute.
  setKind(lpv, nullptr);
  setKind(bank, nullptr);
  EXPECT_FALSE(readModelFileContent(lpv).isBank());
  EXPECT_TRUE(readModelFileContent(bank).isBank());
  EXPECT_THROW(readModelFile(bank), FileError);
  // An aDMDc file without /bank groups (members under /points only) is still a bank.
  ModelFileContent pointsOnly;
  pointsOnly.lpv = b.lpv;
  writeModelFile(pointsOnly, bank);
  setKind(bank, nullptr);
  EXPECT_TRUE(readModelFileContent(bank).isBank());
  try {
    readModelFile(bank);
    ADD_FAILURE() << "readModelFile accepted an aDMDc file";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("bank of independent local models"), std::string::npos) << e.what();
  }
  // Contradicting and unknown kinds.
  writeModelFile(b, bank);
  setKind(bank, "lpv");
  try {
    readModelFileContent(bank);
    ADD_FAILURE() << "kind = lpv with /bank groups accepted";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("kind = 'lpv'"), std::string::npos) << e.what();
  }
  setKind(lpv, "table");
  try {
    readModelFileContent(lpv);
    ADD_FAILURE() << "kind = table accepted";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("kind = 'table'"), std::string::npos) << e.what();
  }
}

TEST(ModelFile, ValidationErrorsNameTheObject) {
  test::TempDir tmp;
  const std::string path = (tmp / "m.h5").string();
  writeModelFile(sampleModel(), path);
  auto edit = [&](auto fn) {
    hid_t fid = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(fid, 0);
    fn(fid);
    H5Fclose(fid);
  };
  auto replace = [&](hid_t fid, const char* obj, const Eigen::MatrixXd& m) {
    H5Ldelete(fid, obj, H5P_DEFAULT);
    hsize_t dims[2] = {static_cast<hsize_t>(m.rows()), static_cast<hsize_t>(m.cols())};
    hid_t sp = H5Screate_simple(2, dims, nullptr);
    hid_t d = H5Dcreate2(fid, obj, H5T_IEEE_F64LE, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> r = m;
    H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, r.data());
    H5Dclose(d);
    H5Sclose(sp);
  };
  // Wrong shape of G at one point.
  edit([&](hid_t f) { replace(f, "/points/V30/G", Eigen::MatrixXd::Ones(6, 3)); });
  std::string e = errorOf(path);
  EXPECT_NE(e.find("points/V30/G"), std::string::npos) << e;
  EXPECT_NE(e.find("[6, 3]"), std::string::npos) << e;
  EXPECT_NE(e.find("[6, 2]"), std::string::npos) << e;
  // NaN entry.
  writeModelFile(sampleModel(), path);
  Eigen::MatrixXd F = sampleModel().points[0].F;
  F(2, 4) = std::nan("");
  edit([&](hid_t f) { replace(f, "/points/V20/F", F); });
  e = errorOf(path);
  EXPECT_NE(e.find("points/V20/F"), std::string::npos) << e;
  EXPECT_NE(e.find("[2, 4]"), std::string::npos) << e;
  // Missing dataset.
  writeModelFile(sampleModel(), path);
  edit([&](hid_t f) { H5Ldelete(f, "/points/V40/ybar", H5P_DEFAULT); });
  e = errorOf(path);
  EXPECT_NE(e.find("ybar"), std::string::npos) << e;
  EXPECT_NE(e.find(path), std::string::npos) << e;
  // A dataset file is not a model file.
  writeModelFile(sampleModel(), path);
  edit([&](hid_t f) {
    hid_t r = H5Gopen2(f, "/", H5P_DEFAULT);
    H5Adelete(r, "format");
    H5Gclose(r);
  });
  e = errorOf(path);
  EXPECT_NE(e.find("format"), std::string::npos) << e;
  // Not HDF5 at all.
  std::ofstream((tmp / "junk.h5").string()) << "not hdf5";
  EXPECT_THROW(readModelFile((tmp / "junk.h5").string()), FileError);
}

TEST(ModelFile, WriteNeverOverwritesAnInputAndFailsCleanly) {
  test::TempDir tmp;
  const std::string in = (tmp / "data.h5").string();
  std::ofstream(in) << "dataset";
  ModelWriteOptions o;
  o.inputs = {in};
  EXPECT_THROW(writeModelFile(sampleModel(), in, o), FileError);
  std::ifstream check(in);
  std::string s;
  check >> s;
  EXPECT_EQ(s, "dataset");
  // An invalid model throws before anything is created.
  LpvModel bad = sampleModel();
  bad.points[1].G.resize(6, 5);
  EXPECT_THROW(writeModelFile(bad, (tmp / "bad.h5").string()), InputError);
  EXPECT_FALSE(std::filesystem::exists(tmp / "bad.h5"));
}

TEST(ModelExport, JsonHasTheSameContent) {
  ModelFileContent c;
  c.lpv = sampleModel();
  const auto j = modelToJson(c);
  EXPECT_EQ(j["format"], "snaprom-model");
  EXPECT_EQ(j["order"], 6);
  EXPECT_EQ(j["options"]["gramian"], "impulse");
  EXPECT_EQ(j["points"]["V30"]["G"].size(), 6u);
  EXPECT_EQ(j["points"]["V30"]["G"][0].size(), 2u);
  EXPECT_EQ(j["points"]["V30"]["H"][2][5].get<double>(), c.lpv.points[1].H(2, 5));
  EXPECT_EQ(j["basis"]["V"][5][0].get<double>(), c.lpv.V(5, 0));
}

TEST(ModelExport, CHeaderRejectsBadPrefix) {
  ModelFileContent c;
  c.lpv = sampleModel();
  CHeaderOptions o;
  o.prefix = "9lives";
  EXPECT_THROW(modelToCHeader(c, o), OptionError);
  o.prefix = "wing_1";
  const std::string h = modelToCHeader(c, o);
  EXPECT_NE(h.find("#define WING_1_NZ 6"), std::string::npos);
  EXPECT_NE(h.find("static const double wing_1_F[3][6][6]"), std::string::npos);
}

}  // namespace
}  // namespace snaprom
