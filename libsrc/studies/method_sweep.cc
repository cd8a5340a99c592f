#include "studies/method_sweep.h"

#include <algorithm>
#include <chrono>
#include <sstream>

#include "core/error.h"
#include "core/threading.h"
#include "lpv/lpv_simulator.h"

namespace snaprom {

const char* toString(Method m) {
  switch (m) {
    case Method::dmdc:
      return "dmdc";
    case Method::admdc:
      return "admdc";
    case Method::iorom:
      return "iorom";
    case Method::bmd:
      return "bmd";
  }
  return "bmd";
}

Method methodFromString(const std::string& s) {
  if (s == "dmdc") return Method::dmdc;
  if (s == "admdc") return Method::admdc;
  if (s == "iorom") return Method::iorom;
  if (s == "bmd") return Method::bmd;
  throw OptionError("methods", s, "expected dmdc, admdc, iorom or bmd");
}

std::vector<Method> methodsFromList(const std::string& list) {
  std::vector<Method> out;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(methodFromString(item));
  if (out.empty()) throw OptionError("methods", list, "no method given");
  return out;
}

std::string methodLabel(const std::string& m) {
  if (m == "bmd") return "BMD";
  if (m == "iorom") return "IOROM";
  if (m == "admdc") return "aDMDc";
  if (m == "dmdc") return "DMDc";
  return m;
}

void MethodOptions::validate() const {
  dmdc.validate();
  iorom.validate();
  bmd.validate();
}

namespace {

double seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Fits the sweep over ascending `orders`. When some order exceeds the data's rank (InputError),
// finds the longest feasible prefix by bisection (only on failure) and fits that.
template <typename FitFn>
auto sweepDroppingInfeasible(std::vector<int> orders, FitFn fit, const char* method) {
  using Sweep = decltype(fit(orders));
  std::string error;
  try {
    return std::make_pair(orders, fit(orders));
  } catch (const InputError& e) {
    error = e.what();
  }
  std::size_t lo = 0, hi = orders.size();
  Sweep best{};
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    const std::vector<int> head(orders.begin(), orders.begin() + mid);
    try {
      best = fit(head);
      lo = mid;
    } catch (const InputError&) {
      hi = mid;
    }
  }
  if (lo == 0) throw InputError(std::string(method) + ": no order could be fitted: " + error);
  orders.resize(lo);
  return std::make_pair(orders, std::move(best));
}

// Moves the fits of a sweep into study models; `attach` moves the model (bank or LPV) of one fit.
template <typename Sweep, typename Attach>
void collect(Method method, Sweep& sweep, MethodSweep& out, Attach attach) {
  for (auto& w : sweep.warnings) out.warnings.push_back(w);
  for (auto& f : sweep.fits) {
    StudyModel m;
    m.method = method;
    m.order = f.result.order;
    attach(f, m);
    m.result = std::move(f.result);
    out.models.push_back(std::move(m));
  }
}

}  // namespace

MethodSweep fitMethodSweep(Method method, const RomData& data, const std::vector<GramianFactors>* gramians,
                           const std::vector<int>& orders, const MethodOptions& options) {
  const SerialBlas serial_blas;  // the threading policy (core/threading.h)
  options.validate();
  if (orders.empty()) throw OptionError("orders", "(empty)", "give at least one order");
  MethodSweep out;
  out.method = method;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<int> sorted = orders;
  std::sort(sorted.begin(), sorted.end());
  sorted.erase(std::unique(sorted.begin(), sorted.end()), sorted.end());
  std::vector<int> fitted;
  switch (method) {
    case Method::dmdc:
    case Method::admdc: {
      DmdcOptions o = options.dmdc;
      o.algebraic = method == Method::admdc ? options.dmdc.algebraic : false;
      auto [ok, sweep] = sweepDroppingInfeasible(
          sorted, [&](const std::vector<int>& ord) { return fitAdmdcSweep(data, o, ord); }, toString(method));
      fitted = ok;
      collect(method, sweep, out,
              [](auto& f, StudyModel& m) { m.bank = std::make_shared<AdmdcBank>(std::move(f.bank)); });
      break;
    }
    case Method::iorom:
    case Method::bmd: {
      if (method == Method::bmd && (!gramians || gramians->size() != data.points.size()))
        throw InputError("bmd: Gramian factors of every grid point are required");
      auto [ok, sweep] = sweepDroppingInfeasible(
          sorted,
          [&](const std::vector<int>& ord) {
            return method == Method::iorom ? fitIoromSweep(data, options.iorom, ord)
                                           : fitBmdSweep(data, *gramians, options.bmd, ord);
          },
          toString(method));
      fitted = ok;
      collect(method, sweep, out,
              [](auto& f, StudyModel& m) { m.lpv = std::make_shared<LpvModel>(std::move(f.model)); });
      break;
    }
  }
  out.orders.clear();
  for (const auto& m : out.models) out.orders.push_back(m.order);
  if (out.orders.size() < sorted.size()) {
    std::ostringstream os;
    os << toString(method) << ": orders above " << (out.orders.empty() ? 0 : out.orders.back())
       << " exceed the rank of the data and were not fitted (" << sorted.size() - out.orders.size()
       << " dropped)";
    out.warnings.push_back({"orders_dropped", os.str()});
  }
  (void)fitted;
  out.fit_seconds = seconds(t0);
  return out;
}

Prediction predict(const StudyModel& model, const Eigen::Ref<const Eigen::MatrixXd>& rho,
                   const Eigen::Ref<const Eigen::MatrixXd>& u, const Eigen::VectorXd* x0) {
  Prediction p;
  const auto t0 = std::chrono::steady_clock::now();
  if (model.lpv) {
    LpvSimulationOptions so;
    so.out_of_grid = LpvSimulationOptions::Policy::clamp;
    Eigen::VectorXd z0 = Eigen::VectorXd::Zero(model.lpv->nz());
    if (x0 && x0->size() > 0 && model.lpv->hasBasis()) z0 = initialReducedState(*model.lpv, rho.col(0), *x0);
    auto r = simulate(*model.lpv, rho, u, z0, so);
    p.y = std::move(r.y);
    p.outside_samples = r.outside_samples;
    p.warnings = std::move(r.warnings);
  } else if (model.bank) {
    BankSimulationOptions bo;
    bo.out_of_grid = OutOfGrid::clamp;
    // Members start from x_0 in their own POD coordinates, as the LPV path does (banks stored
    // without bases start at their trims).
    if (x0 && x0->size() > 0 && model.bank->nx() == x0->size()) bo.initial_state = *x0;
    auto r = simulateBank(*model.bank, rho, u, bo);
    p.y = std::move(r.y);
    p.outside_samples = r.outside_samples;
    p.warnings = std::move(r.warnings);
  } else {
    throw InputError("predict: empty model");
  }
  p.seconds_per_step = seconds(t0) / std::max<Eigen::Index>(1, u.cols());
  return p;
}

}  // namespace snaprom
