#include "support/test_support.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>

namespace snaprom::test {

namespace fs = std::filesystem;

fs::path dataDir() {
  if (const char* e = std::getenv("SNAPROM_DATA_DIR"); e && *e) {
    if (fs::is_directory(e)) return fs::path(e);
    return {};
  }
  fs::path p(SNAPROM_DEFAULT_DATA_DIR);
  if (fs::is_directory(p)) return fs::weakly_canonical(p);
  return {};
}

// SNAPROM_DATA_REQUIRED=1 (scripts/test.sh under CI=true): missing reference data is a failure of the
// realdata test that asked for it (SNAPROM_REQUIRE_DATA then skips, but a test with a failure is
// reported as failed, not skipped).
fs::path dataPath(const std::string& sub) {
  const fs::path d = dataDir();
  const fs::path p = d.empty() ? fs::path() : d / sub;
  if (!p.empty() && fs::exists(p)) return p;
  if (const char* e = std::getenv("SNAPROM_DATA_REQUIRED"); e && std::string(e) == "1")
    ADD_FAILURE() << "reference data '" << sub << "' not found under ../shared/data or $SNAPROM_DATA_DIR, "
                  << "and SNAPROM_DATA_REQUIRED=1 (CI): realdata tests must run, not skip";
  return {};
}

namespace {
::testing::AssertionResult compare(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                   const Eigen::Ref<const Eigen::MatrixXd>& B, double tol,
                                   const std::string& what, bool relative) {
  if (A.rows() != B.rows() || A.cols() != B.cols())
    return ::testing::AssertionFailure() << what << ": size " << A.rows() << "x" << A.cols()
                                         << " vs expected " << B.rows() << "x" << B.cols();
  Eigen::Index wi = 0, wj = 0;
  double worst = -1;
  for (Eigen::Index j = 0; j < A.cols(); ++j)
    for (Eigen::Index i = 0; i < A.rows(); ++i) {
      const double d = std::abs(A(i, j) - B(i, j));
      if (!(d <= worst)) {  // also catches NaN
        worst = d;
        wi = i;
        wj = j;
      }
    }
  const double diff = (A - B).norm(), ref = B.norm();
  const double err = relative ? diff / std::max(ref, 1e-300) : worst;
  if (A.size() == 0 || err <= tol) return ::testing::AssertionSuccess();
  std::ostringstream os;
  os.precision(17);
  os << what << " (" << A.rows() << "x" << A.cols()
     << "): " << (relative ? "relative Frobenius error " : "max abs error ") << err << " > tol " << tol
     << "; worst entry (" << wi << "," << wj << ") = " << A(wi, wj) << " vs expected " << B(wi, wj)
     << "; norms " << A.norm() << " vs " << ref;
  return ::testing::AssertionFailure() << os.str();
}
}  // namespace

::testing::AssertionResult matricesNear(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                        const Eigen::Ref<const Eigen::MatrixXd>& B, double tol,
                                        const std::string& what) {
  return compare(A, B, tol, what, true);
}

::testing::AssertionResult matricesNearAbs(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                           const Eigen::Ref<const Eigen::MatrixXd>& B, double tol,
                                           const std::string& what) {
  return compare(A, B, tol, what, false);
}

std::uint64_t testSeed(std::uint64_t fallback) {
  static bool printed = false;
  std::uint64_t s = fallback;
  if (const char* e = std::getenv("SNAPROM_TEST_SEED"); e && *e) s = std::strtoull(e, nullptr, 10);
  if (!printed) {
    std::cout << "[ seed     ] SNAPROM_TEST_SEED=" << s << "\n";
    printed = true;
  }
  return s;
}

TempDir::TempDir() {
  std::random_device rd;
  for (int i = 0; i < 100; ++i) {
    fs::path p = fs::temp_directory_path() / ("snaprom-test-" + std::to_string(rd()));
    if (fs::create_directory(p)) {
      path_ = p;
      return;
    }
  }
  throw std::runtime_error("cannot create a temporary folder");
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

std::string cliPath() {
  if (const char* e = std::getenv("SNAPROM_CLI_PATH"); e && *e) return e;
  return SNAPROM_CLI;
}

fs::path sourceDir() {
  return fs::path(SNAPROM_SOURCE_DIR);
}

namespace {
std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace

std::string readText(const fs::path& path) {
  return slurp(path);
}

CliResult runCli(const std::string& args, const fs::path& cwd) {
  CliResult r;
  TempDir tmp;
  const fs::path out = tmp / "out", err = tmp / "err";
  std::string cmd;
  if (!cwd.empty()) cmd += "cd '" + cwd.string() + "' && ";
  cmd += "'" + cliPath() + "' " + args + " </dev/null >'" + out.string() + "' 2>'" + err.string() + "'";
  const int status = std::system(cmd.c_str());
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

}  // namespace snaprom::test

namespace snaprom::test {

std::string chromiumPath() {
  for (const char* p : {"/usr/bin/chromium", "/usr/bin/chromium-browser"})
    if (fs::exists(p)) return p;
  return {};
}

BrowserRender renderInBrowser(const fs::path& html, const fs::path& workdir, int width, int height) {
  BrowserRender r;
  const std::string chrome = chromiumPath();
  if (chrome.empty()) return r;
  r.available = true;
  const std::string flags =
      " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run --disable-background-networking"
      " --disable-component-update --disable-sync --enable-logging=stderr --v=0 --user-data-dir='" +
      (workdir / "profile").string() + "' --window-size=" + std::to_string(width) + "," +
      std::to_string(height);
  const std::string url = "'file://" + fs::absolute(html).string() + "'";
  r.screenshot = workdir / "screenshot.png";
  const std::string log1 = (workdir / "log1").string(), log2 = (workdir / "log2").string();
  const std::string domf = (workdir / "dom.html").string();
  int s = std::system(
      ("timeout 60 '" + chrome + "'" + flags + " --dump-dom " + url + " >'" + domf + "' 2>'" + log1 + "'")
          .c_str());
  r.exit_code = WIFEXITED(s) ? WEXITSTATUS(s) : -1;
  s = std::system(("cd '" + workdir.string() + "' && timeout 60 '" + chrome + "'" + flags +
                   " --screenshot='" + r.screenshot.string() + "' " + url + " >/dev/null 2>'" + log2 + "'")
                      .c_str());
  if (r.exit_code == 0) r.exit_code = WIFEXITED(s) ? WEXITSTATUS(s) : -1;
  r.dom = slurp(domf);
  r.log = slurp(log1) + slurp(log2);
  return r;
}

PageLayout measurePage(const fs::path& html, const fs::path& workdir, int width, int height) {
  PageLayout l;
  std::string page = slurp(html);
  const std::string script =
      "<script>window.addEventListener('load',function(){var r=0,v=0;"
      "document.querySelectorAll('table,figure,svg,pre').forEach(function(e){"
      "r=Math.max(r,Math.ceil(e.getBoundingClientRect().right));});"
      "document.querySelectorAll('svg').forEach(function(e){var b=e.getBoundingClientRect();"
      "if(b.width>0&&b.height>0)v++;});"
      "var p=document.createElement('pre');p.id='snaprom-layout';p.textContent='layout '+"
      "document.documentElement.scrollWidth+' '+window.innerWidth+' '+r+' '+v+' end';"
      "document.body.appendChild(p);});</script>";
  const auto at = page.rfind("</body>");
  page.insert(at == std::string::npos ? page.size() : at, script);
  // Next to the original, so relative links still resolve.
  const fs::path copy = html.parent_path() / ("layout_check_" + html.filename().string());
  { std::ofstream(copy) << page; }
  l.render = renderInBrowser(copy, workdir, width, height);
  fs::remove(copy);
  const std::string mark = "id=\"snaprom-layout\">layout ";
  const auto p = l.render.dom.find(mark);
  if (p != std::string::npos) {
    std::istringstream in(l.render.dom.substr(p + mark.size()));
    in >> l.scroll_width >> l.window_width >> l.widest_right >> l.visible_svgs;
    if (!in) l.scroll_width = -1;
  }
  return l;
}

}  // namespace snaprom::test
