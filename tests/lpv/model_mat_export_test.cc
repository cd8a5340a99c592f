// `snaprom export --format mat` (lpv/model_export.h): the .mat file read back with matio holds every
// array of the model exactly (3-D stacks F(:,:,j) = F_j, trims as columns, strings, logical), the
// optional n_x-sized arrays follow the options, and banks are refused by every interpolating export.
#include <gtest/gtest.h>
#include <matio.h>

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/error.h"
#include "lpv/model_export.h"
#include "lpv/model_file.h"
#include "lpv_test_models.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

struct MatDeleter {
  void operator()(mat_t* m) const { Mat_Close(m); }
  void operator()(matvar_t* v) const { Mat_VarFree(v); }
};

// A .mat file read back through matio directly (independent of io/mat_file.h's reader).
class MatReadBack {
 public:
  explicit MatReadBack(const std::string& path) : mat_(Mat_Open(path.c_str(), MAT_ACC_RDONLY)) {
    if (!mat_) throw std::runtime_error("cannot open " + path);
  }
  bool has(const std::string& name) {
    std::unique_ptr<matvar_t, MatDeleter> v(Mat_VarReadInfo(mat_.get(), name.c_str()));
    return v != nullptr;
  }
  std::unique_ptr<matvar_t, MatDeleter> var(const std::string& name) {
    std::unique_ptr<matvar_t, MatDeleter> v(Mat_VarRead(mat_.get(), name.c_str()));
    if (!v) throw std::runtime_error("no variable " + name);
    return v;
  }
  std::vector<std::size_t> dims(const std::string& name) {
    auto v = var(name);
    return std::vector<std::size_t>(v->dims, v->dims + v->rank);
  }
  // Slab j of an [r, c, n] double array (or the whole 2-D array for j = 0 and rank 2).
  Eigen::MatrixXd slab(const std::string& name, std::size_t j) {
    auto v = var(name);
    EXPECT_EQ(v->class_type, MAT_C_DOUBLE) << name;
    const std::size_t r = v->dims[0], c = v->dims[1];
    const std::size_t n = v->rank >= 3 ? v->dims[2] : 1;
    EXPECT_LT(j, n) << name;
    return Eigen::Map<const Eigen::MatrixXd>(static_cast<const double*>(v->data) + j * r * c,
                                             static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c));
  }
  Eigen::MatrixXd matrix(const std::string& name) { return slab(name, 0); }
  std::string text(const std::string& name) { return chars(var(name).get()); }
  std::vector<std::string> texts(const std::string& name) {
    auto v = var(name);
    EXPECT_EQ(v->class_type, MAT_C_CELL) << name;
    std::vector<std::string> out;
    const std::size_t n = v->dims[0] * v->dims[1];
    for (std::size_t i = 0; i < n; ++i) out.push_back(chars(Mat_VarGetCell(v.get(), static_cast<int>(i))));
    return out;
  }
  bool logical(const std::string& name) {
    auto v = var(name);
    EXPECT_TRUE(v->isLogical) << name;
    return *static_cast<const mat_uint8_t*>(v->data) != 0;
  }

 private:
  static std::string chars(matvar_t* v) {
    EXPECT_EQ(v->class_type, MAT_C_CHAR);
    std::string s;
    const std::size_t n = v->dims[0] * v->dims[1];
    for (std::size_t i = 0; i < n; ++i) {
      const unsigned c = v->data_type == MAT_T_UINT8 || v->data_type == MAT_T_UTF8
                             ? static_cast<const mat_uint8_t*>(v->data)[i]
                             : static_cast<const mat_uint16_t*>(v->data)[i];
      s += static_cast<char>(c);  // the tests use ASCII
    }
    return s;
  }
  std::unique_ptr<mat_t, MatDeleter> mat_;
};

LpvModel sampleModel(bool algebraic) {
  const auto sys = test::makeAffineSystem(6, 2, 3, 77, algebraic);
  LpvModel m = test::gridModel(sys, {20, 30, 40, 50}, algebraic);
  m.method = "bmd";
  m.options_json = R"({"order": 6, "gramian": "runs"})";
  m.interpolation = Interpolation::monotone_cubic;
  m.out_of_grid = OutOfGrid::clamp;
  m.point_ids = {"V20", "V30", "V40", "V50"};
  return m;
}

// Every per-point array equals the model's, bit for bit.
void expectModelInMat(const LpvModel& m, MatReadBack& r) {
  const std::size_t ng = m.points.size();
  const bool alg = m.algebraic();
  for (const char* name : {"F", "G", "L", "H", "D", "P"}) {
    const auto d = r.dims(name);
    ASSERT_EQ(d.size(), ng > 1 ? 3u : 2u) << name;
    if (ng > 1) {
      EXPECT_EQ(d[2], ng) << name;
    }
  }
  for (std::size_t j = 0; j < ng; ++j) {
    const LocalModel& p = m.points[j];
    const std::string at = " at point " + std::to_string(j);
    EXPECT_TRUE(test::matricesNearAbs(r.slab("F", j), p.F, 0.0, "F" + at));
    EXPECT_TRUE(test::matricesNearAbs(r.slab("G", j), p.G, 0.0, "G" + at));
    EXPECT_TRUE(test::matricesNearAbs(r.slab("H", j), p.H, 0.0, "H" + at));
    EXPECT_TRUE(test::matricesNearAbs(r.slab("D", j), p.D, 0.0, "D" + at));
    EXPECT_TRUE(test::matricesNearAbs(r.slab("L", j), alg ? p.L : Eigen::MatrixXd::Zero(p.nz(), p.nu()), 0.0,
                                      "L" + at));
    EXPECT_TRUE(test::matricesNearAbs(r.slab("P", j), alg ? p.P : Eigen::MatrixXd::Zero(p.ny(), p.nu()), 0.0,
                                      "P" + at));
    const auto jj = static_cast<Eigen::Index>(j);
    EXPECT_TRUE(test::matricesNearAbs(r.matrix("zbar").col(jj), p.zbar, 0.0, "zbar" + at));
    EXPECT_TRUE(test::matricesNearAbs(r.matrix("ubar").col(jj), p.ubar, 0.0, "ubar" + at));
    EXPECT_TRUE(test::matricesNearAbs(r.matrix("ybar").col(jj), p.ybar, 0.0, "ybar" + at));
  }
  EXPECT_TRUE(test::matricesNearAbs(r.matrix("grid_rho"), m.grid.points(), 0.0, "grid_rho"));
}

TEST(ModelMatExport, EveryArrayReadsBackExactly) {
  test::TempDir tmp;
  const LpvModel m = sampleModel(true);
  ModelFileContent c;
  c.lpv = m;
  MatExportOptions o;
  o.source = "M.h5";
  const std::string path = (tmp / "m.mat").string();
  writeModelMatFile(c, path, o);
  MatReadBack r(path);
  expectModelInMat(m, r);
  EXPECT_EQ(r.text("file_format"), "snaprom-model");
  EXPECT_EQ(r.text("kind"), "lpv");
  EXPECT_EQ(r.text("method"), "bmd");
  EXPECT_EQ(r.text("interpolation"), "monotone_cubic");
  EXPECT_EQ(r.text("out_of_grid"), "clamp");
  EXPECT_EQ(r.text("options"), m.options_json);
  EXPECT_EQ(r.text("source"), "M.h5");
  EXPECT_EQ(r.texts("parameter_names"), std::vector<std::string>{"V"});
  EXPECT_EQ(r.texts("point_ids"), (std::vector<std::string>{"V20", "V30", "V40", "V50"}));
  EXPECT_TRUE(r.logical("algebraic"));
  EXPECT_EQ(r.matrix("dt")(0, 0), m.dt);
  EXPECT_EQ(r.matrix("n_z")(0, 0), 6.0);
  EXPECT_EQ(r.matrix("n_u")(0, 0), 2.0);
  EXPECT_EQ(r.matrix("n_y")(0, 0), 3.0);
  EXPECT_EQ(r.matrix("n_x")(0, 0), 6.0);
  EXPECT_TRUE(test::matricesNearAbs(r.matrix("V"), m.V, 0.0, "V"));
  for (std::size_t j = 0; j < m.points.size(); ++j) {
    EXPECT_TRUE(test::matricesNearAbs(r.slab("W", j), m.points[j].W, 0.0, "W"));
    EXPECT_TRUE(test::matricesNearAbs(r.matrix("xbar").col(static_cast<Eigen::Index>(j)), m.points[j].xbar,
                                      0.0, "xbar"));
  }
}

TEST(ModelMatExport, WithoutAlgebraicTermsAndBasisOnATwoParameterGrid) {
  test::TempDir tmp;
  const auto sys = test::makeAffineSystem(4, 1, 2, 5, false);
  LpvModel m;
  m.method = "iorom";
  m.dt = 0.05;
  Eigen::MatrixXd g(6, 2);
  g << 1, 10, 1, 20, 2, 10, 2, 20, 3, 10, 3, 20;
  m.grid = Grid(g, {"mach", "alt"});
  for (Eigen::Index j = 0; j < 6; ++j) {
    LocalModel p = sys.frozen(g(j, 0) + 0.1 * g(j, 1));
    p.L.resize(0, 0);
    p.P.resize(0, 0);
    p.W.resize(0, 0);
    m.points.push_back(p);
  }
  ModelFileContent c;
  c.lpv = m;
  MatExportOptions o;
  o.include_basis = o.include_test_spaces = o.include_state_trims = false;
  const std::string path = (tmp / "m.mat").string();
  writeModelMatFile(c, path, o);
  MatReadBack r(path);
  expectModelInMat(m, r);
  EXPECT_FALSE(r.logical("algebraic"));
  EXPECT_EQ(r.texts("parameter_names"), (std::vector<std::string>{"mach", "alt"}));
  EXPECT_EQ(r.texts("point_ids"), (std::vector<std::string>{"P000", "P001", "P002", "P003", "P004", "P005"}));
  EXPECT_FALSE(r.has("V"));
  EXPECT_FALSE(r.has("W"));
  EXPECT_FALSE(r.has("xbar"));
}

// A bank as `snaprom fit --method admdc` writes it: local models under /points and /bank groups.
ModelFileContent bankContent() {
  ModelFileContent c;
  c.lpv = sampleModel(true);
  c.lpv.method = "admdc";
  for (Eigen::Index j = 0; j < c.lpv.grid.size(); ++j) {
    ModelBankEntry e;
    e.rho = c.lpv.grid.point(j);
    e.arrays["Uhat"] = c.lpv.V;
    e.arrays["Atilde"] = c.lpv.points[j].F;
    c.bank.push_back(e);
  }
  return c;
}

void expectBankRefused(const std::function<void()>& f, const std::string& consumer) {
  try {
    f();
    ADD_FAILURE() << consumer << " accepted a bank";
  } catch (const InputError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find(consumer), std::string::npos) << w;
    EXPECT_NE(w.find("bank of independent local models"), std::string::npos) << w;
    EXPECT_NE(w.find("must not be interpolated"), std::string::npos) << w;
    EXPECT_NE(w.find("B.h5"), std::string::npos) << w;
  }
}

TEST(ModelMatExport, BanksAreRefusedByTheInterpolatingExports) {
  test::TempDir tmp;
  const std::string path = (tmp / "b.mat").string();
  ModelFileContent bank = bankContent();
  MatExportOptions mo;
  mo.source = "B.h5";
  CHeaderOptions co;
  co.source = "B.h5";
  expectBankRefused([&] { writeModelMatFile(bank, path, mo); }, "MAT export");
  expectBankRefused([&] { modelToCHeader(bank, co); }, "C header export");
  EXPECT_FALSE(std::filesystem::exists(path));
  // A file from before the `kind` attribute: classified by its method alone.
  bank.bank.clear();
  expectBankRefused([&] { writeModelMatFile(bank, path, mo); }, "MAT export");
  // An explicit kind wins over the method.
  bank.declared_kind = "lpv";
  EXPECT_NO_THROW(writeModelMatFile(bank, path, mo));
  // The JSON export is a dump of the file, banks included, and says what it is.
  EXPECT_EQ(modelToJson(bankContent())["kind"], "bank");
  ModelFileContent lpv;
  lpv.lpv = sampleModel(false);
  EXPECT_EQ(modelToJson(lpv)["kind"], "lpv");
}

}  // namespace
}  // namespace snaprom
