#include "solvers/dataset_generator.h"

#include <omp.h>
#if defined(__linux__)
#include <sys/mman.h>
#include <unistd.h>
#endif

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <ctime>
#include <memory>
#include <sstream>

#include "core/error.h"
#include "core/memory_budget.h"
#include "core/parallel_for.h"
#include "core/threading.h"
#include "signals/chirp.h"
#include "signals/impulse_sequence.h"
#include "signals/prbs.h"
#include "signals/detail/random.h"
#include "signals/random_hold.h"
#include "signals/sine.h"
#include "solvers/frozen_plant.h"

namespace snaprom {
namespace {

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::vector<double> defaultSpeeds() {
  std::vector<double> v;
  for (int i = 0; i < 16; ++i) v.push_back(20.0 + 2.0 * i);
  return v;
}

// The plant's configuration JSON with the dataset-level dt override applied.
nlohmann::json plantConfig(const DatasetGeneratorOptions& o) {
  nlohmann::json j = o.plant == "wing" ? o.wing : o.typical_section;
  if (!j.is_object()) j = nlohmann::json::object();
  if (o.dt > 0.0) {
    j["dt"] = o.dt;
    j["cfl_one"] = false;
  }
  return j;
}

PlantFamily family(const DatasetGeneratorOptions& o) {
  return o.plant == "wing" ? wingFamily(plantConfig(o)) : typicalSectionFamily(plantConfig(o));
}

std::unique_ptr<FrozenPlant> makePlant(const DatasetGeneratorOptions& o, double V) {
  return o.plant == "wing" ? makeWingPlant(plantConfig(o), V) : makeTypicalSectionPlant(plantConfig(o), V);
}

// docs/plant.md §2.6 training amplitudes by input name (α 1°, rates 0.2 rad/s, morphing / flap 2°).
double defaultAmplitude(const std::string& name) {
  if (name == "alpha") return M_PI / 180.0;
  if (name == "p" || name == "q" || name == "r") return 0.2;
  return 2.0 * M_PI / 180.0;
}

Eigen::VectorXd amplitudesFor(const DatasetGeneratorOptions& o, const PlantFamily& f) {
  Eigen::VectorXd a(static_cast<Eigen::Index>(f.inputs.size()));
  for (std::size_t c = 0; c < f.inputs.size(); ++c)
    a(static_cast<Eigen::Index>(c)) = defaultAmplitude(f.inputs[c]);
  for (auto& [k, v] : o.amplitudes.items()) {
    const auto it = std::find(f.inputs.begin(), f.inputs.end(), k);
    if (it == f.inputs.end()) {
      std::string names;
      for (auto& n : f.inputs) names += (names.empty() ? "" : ", ") + n;
      throw OptionError("amplitudes." + k, v.dump(),
                        "unknown input name; the " + f.name + " inputs are " + names);
    }
    if (!v.is_number() || !(v.get<double>() > 0.0))
      throw OptionError("amplitudes." + k, v.dump(), "must be a number > 0");
    a(it - f.inputs.begin()) = v.get<double>();
  }
  return a;
}

std::vector<int> impulseChannels(const DatasetGeneratorOptions& o, const PlantFamily& f) {
  std::vector<int> ch;
  if (o.impulse_inputs.empty()) {
    for (std::size_t c = 0; c < f.inputs.size(); ++c) ch.push_back(static_cast<int>(c));
    return ch;
  }
  for (auto& n : o.impulse_inputs) {
    const auto it = std::find(f.inputs.begin(), f.inputs.end(), n);
    if (it == f.inputs.end())
      throw OptionError("impulse_inputs", n, "unknown input name of the " + f.name + " plant");
    ch.push_back(static_cast<int>(it - f.inputs.begin()));
  }
  return ch;
}

// Maps the pages of a freshly allocated state array in one call (Linux ≥ 5.14 MADV_POPULATE_WRITE)
// instead of one page fault per 4 KiB on first write: the default set fills ~0.5 GB, and in a VM
// the faults cost more CPU than the simulation (measured: system time 0.38 s → 0.05 s per 270 MB).
// Only an optimisation: where unsupported, the pages fault in as usual.
void prefault(Eigen::MatrixXd& m) {
#if defined(__linux__) && defined(MADV_POPULATE_WRITE)
  static const std::uintptr_t page = static_cast<std::uintptr_t>(sysconf(_SC_PAGESIZE));
  const std::uintptr_t a = reinterpret_cast<std::uintptr_t>(m.data());
  const std::uintptr_t b = (a + page - 1) & ~(page - 1),
                       e = (a + sizeof(double) * static_cast<std::uintptr_t>(m.size())) & ~(page - 1);
  if (e > b) madvise(reinterpret_cast<void*>(b), e - b, MADV_POPULATE_WRITE);
#else
  (void)m;
#endif
}

// Runs the plant from the columns of X0 with inputs U[i] (n_u × (T_i+1)); u_{T+1} = u_T for the last
// output. The runs go side by side through FrozenPlant::stepBatch (bit-identical to one at a time);
// they are ordered by decreasing length so that the runs still going are always the leading columns.
std::vector<Trajectory> runBatch(const FrozenPlant& p, const std::vector<Eigen::MatrixXd>& U,
                                 const Eigen::MatrixXd& X0) {
  const std::size_t nb = U.size();
  std::vector<Trajectory> t(nb);
  std::vector<std::size_t> order(nb);
  for (std::size_t i = 0; i < nb; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return U[a].cols() > U[b].cols(); });
  const Eigen::Index n = static_cast<Eigen::Index>(nb);
  Eigen::MatrixXd X(p.nx(), n), Xn(p.nx(), n), Uk(p.nu(), n), Uk1(p.nu(), n);
  for (std::size_t s = 0; s < nb; ++s) {
    const std::size_t i = order[s];
    t[i].u = U[i];
    t[i].x.resize(p.nx(), U[i].cols());
    prefault(t[i].x);
    t[i].y.resize(p.ny(), U[i].cols());
    X.col(static_cast<Eigen::Index>(s)) = X0.col(static_cast<Eigen::Index>(i));
  }
  const Eigen::Index T1max = nb ? U[order[0]].cols() : 0;
  for (Eigen::Index k = 0; k < T1max; ++k) {
    Eigen::Index ns = 0;  // runs that take a step k → k+1
    for (std::size_t s = 0; s < nb; ++s) {
      const std::size_t i = order[s];
      const Eigen::Index T1 = U[i].cols(), c = static_cast<Eigen::Index>(s);
      if (k >= T1) break;
      t[i].x.col(k) = X.col(c);
      t[i].y.col(k) = p.output(X.col(c), U[i].col(k), U[i].col(std::min(k + 1, T1 - 1)));
      if (k + 1 < T1) {
        Uk.col(c) = U[i].col(k);
        Uk1.col(c) = U[i].col(k + 1);
        ++ns;
      }
    }
    if (ns == 0) break;
    p.stepBatch(X.leftCols(ns), Uk.leftCols(ns), Uk1.leftCols(ns), Xn.leftCols(ns));
    X.swap(Xn);  // columns >= ns belong to finished runs
  }
  return t;
}

double decayRatio(const Trajectory& t) {
  const Eigen::VectorXd n = t.x.colwise().norm().transpose();
  const double peak = n.maxCoeff();
  return peak > 0.0 ? n(n.size() - 1) / peak : 0.0;
}

// First p left singular vectors of X (randomised range finder, seeded; Halko et al. 2011), sign-fixed.
Eigen::MatrixXd podDirections(const Eigen::MatrixXd& X, int p, std::uint64_t seed) {
  const Eigen::Index l = std::min<Eigen::Index>(p + 10, std::min(X.rows(), X.cols()));
  internal::SeededRng rng(seed);
  Eigen::MatrixXd Om(X.cols(), l);
  for (Eigen::Index j = 0; j < l; ++j)
    for (Eigen::Index i = 0; i < X.cols(); ++i) Om(i, j) = rng.normal();
  Eigen::MatrixXd Q =
      Eigen::HouseholderQR<Eigen::MatrixXd>(X * Om).householderQ() * Eigen::MatrixXd::Identity(X.rows(), l);
  for (int it = 0; it < 2; ++it) {
    const Eigen::MatrixXd Z = Eigen::HouseholderQR<Eigen::MatrixXd>(X.transpose() * Q).householderQ() *
                              Eigen::MatrixXd::Identity(X.cols(), l);
    Q = Eigen::HouseholderQR<Eigen::MatrixXd>(X * Z).householderQ() * Eigen::MatrixXd::Identity(X.rows(), l);
  }
  const Eigen::MatrixXd Bm = Q.transpose() * X;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(Bm, Eigen::ComputeThinU);
  Eigen::MatrixXd D = Q * svd.matrixU().leftCols(std::min<Eigen::Index>(p, l));
  for (Eigen::Index j = 0; j < D.cols(); ++j) {
    Eigen::Index imax;
    D.col(j).cwiseAbs().maxCoeff(&imax);
    if (D(imax, j) < 0) D.col(j) *= -1.0;
    D.col(j).normalize();
  }
  return D;
}

// Seed 003 Sec. 4.2 sines: channels 0, 2, 4 at f_r/(5π), f_r/(10π), f_r/(20π) Hz, others zero.
Eigen::MatrixXd seedSine(const Eigen::VectorXd& a, double fr, int samples, double dt) {
  signals::SineOptions s;
  s.samples = samples;
  s.dt = dt;
  const double f[3] = {fr / (5 * M_PI), fr / (10 * M_PI), fr / (20 * M_PI)};
  for (Eigen::Index c = 0; c < a.size(); ++c) {
    const bool on = c % 2 == 0 && c <= 4;
    s.frequencies.push_back(on ? f[c / 2] : 0.0);
    s.amplitudes.push_back(on ? a(c) : 0.0);
  }
  return signals::sine(s);
}

Eigen::MatrixXd seedChirp(const Eigen::VectorXd& a, double fr, int samples, double dt) {
  signals::ChirpOptions c;
  c.samples = samples;
  c.dt = dt;
  c.f0 = fr / (50 * M_PI);
  c.f1 = 2.0 * fr / (15 * M_PI);
  c.amplitudes.assign(a.data(), a.data() + a.size());
  return signals::chirp(c);
}

Eigen::MatrixXd prbs9(const Eigen::VectorXd& a, int samples, std::uint64_t seed) {
  signals::PrbsOptions p;
  p.samples = samples;
  p.order = 9;
  p.amplitudes.assign(a.data(), a.data() + a.size());
  p.seed = seed;
  return signals::prbs(p);
}

std::string timestamp() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

template <typename T>
T get(const nlohmann::json& v, const std::string& key) {
  try {
    return v.get<T>();
  } catch (const nlohmann::json::exception&) {
    throw OptionError(key, v.dump(), "wrong JSON type");
  }
}

}  // namespace

void DatasetGeneratorOptions::validate() const {
  if (plant != "wing" && plant != "typical_section")
    throw OptionError("plant", plant, "expected wing or typical_section");
  for (std::size_t i = 0; i < speeds.size(); ++i) {
    if (!(speeds[i] > 0.0) || !std::isfinite(speeds[i]))
      throw OptionError("speeds[" + std::to_string(i) + "]", num(speeds[i]), "must be finite and > 0");
    if (i > 0 && !(speeds[i] > speeds[i - 1]))
      throw OptionError("speeds[" + std::to_string(i) + "]", num(speeds[i]),
                        "speeds must be strictly increasing");
  }
  if (dt < 0.0 || !std::isfinite(dt)) throw OptionError("dt", num(dt), "must be > 0");
  if (samples < 1) throw OptionError("samples", std::to_string(samples), "must be >= 1");
  if (training_signal != "impulse" && training_signal != "random_hold")
    throw OptionError("training_signal", training_signal, "expected impulse or random_hold");
  if (gramian_samples < 1)
    throw OptionError("gramian_samples", std::to_string(gramian_samples), "must be >= 1");
  if (initial_state_directions < 0)
    throw OptionError("initial_state_directions", std::to_string(initial_state_directions), "must be >= 0");
  if (initial_state_amplitude < 0.0)
    throw OptionError("initial_state_amplitude", num(initial_state_amplitude),
                      "must be >= 0 (0 = automatic)");
  if (!(sweep_duration > 0.0)) throw OptionError("sweep_duration", num(sweep_duration), "must be > 0");
  if (!(sweep_start > 0.0)) throw OptionError("sweep_start", num(sweep_start), "must be > 0");
  if (!(sweep_end > 0.0)) throw OptionError("sweep_end", num(sweep_end), "must be > 0");
  for (auto& s : sweep_signals)
    if (s != "sine" && s != "chirp" && s != "prbs")
      throw OptionError("sweep_signals", s, "expected sine, chirp or prbs");
  if (mean_chord < 0.0)
    throw OptionError("mean_chord", num(mean_chord), "must be >= 0 (0 = the plant's chord)");
  const PlantFamily f = family(*this);  // validates the plant configuration (panels, dt, …)
  {
    // Every run is held in memory as [n_x + n_u + n_y, samples + 1] doubles until the file is written.
    const double runs = 2.0 + initial_state_directions + double(f.outputs.size()) + double(f.inputs.size());
    const double rows = double(f.nx) + double(f.inputs.size()) + double(f.outputs.size());
    const double cols = double(std::max(samples, gramian_samples)) + 1.0;
    checkMemoryEstimate(double(std::max<std::size_t>(speeds.size(), 1)) * runs * doubleArrayBytes(rows, cols),
                        "plant generate",
                        num(double(std::max<std::size_t>(speeds.size(), 1))) + " speeds x " + num(runs) +
                            " runs of [" + num(rows) + " x " + num(cols) +
                            "] doubles (samples = " + std::to_string(samples) + ")");
  }
  if (training_signal == "impulse") {
    if (impulse_spacing < 1)
      throw OptionError("impulse_spacing", std::to_string(impulse_spacing), "must be >= 1");
    const int last = 29 + (2 * static_cast<int>(f.inputs.size()) - 1) * impulse_spacing;
    if (samples < last)
      throw OptionError("samples", std::to_string(samples),
                        "the impulse sequence needs samples >= " + std::to_string(last) + " (" +
                            std::to_string(2 * f.inputs.size()) + " impulses every " +
                            std::to_string(impulse_spacing) + " samples from sample 29)");
  }
  amplitudesFor(*this, f);
  impulseChannels(*this, f);
  if (f.dt <= 0.0)
    throw OptionError("dt", num(f.dt), "the plant's sample time depends on V (cfl_one); set dt > 0");
}

DatasetGeneratorOptions DatasetGeneratorOptions::fromJson(const nlohmann::json& j) {
  DatasetGeneratorOptions o;
  if (!j.is_object()) throw OptionError("config", j.dump(), "must be a JSON object");
  for (auto& [k, v] : j.items()) {
    if (k == "plant")
      o.plant = get<std::string>(v, k);
    else if (k == "wing")
      o.wing = v;
    else if (k == "typical_section")
      o.typical_section = v;
    else if (k == "speeds")
      o.speeds = get<std::vector<double>>(v, k);
    else if (k == "dt") {
      o.dt = get<double>(v, k);
      if (!(o.dt > 0.0)) throw OptionError("dt", v.dump(), "must be > 0");
    } else if (k == "samples")
      o.samples = get<int>(v, k);
    else if (k == "training_signal")
      o.training_signal = get<std::string>(v, k);
    else if (k == "impulse_spacing")
      o.impulse_spacing = get<int>(v, k);
    else if (k == "amplitudes") {
      if (!v.is_object())
        throw OptionError("amplitudes", v.dump(), "must be an object {input name: amplitude}");
      o.amplitudes = v;
    } else if (k == "impulse_inputs")
      o.impulse_inputs = get<std::vector<std::string>>(v, k);
    else if (k == "gramian_samples")
      o.gramian_samples = get<int>(v, k);
    else if (k == "initial_state_directions")
      o.initial_state_directions = get<int>(v, k);
    else if (k == "initial_state_amplitude")
      o.initial_state_amplitude = get<double>(v, k);
    else if (k == "adjoint_runs")
      o.adjoint_runs = get<bool>(v, k);
    else if (k == "validation")
      o.validation = get<bool>(v, k);
    else if (k == "s1_speeds")
      o.s1_speeds = get<std::vector<double>>(v, k);
    else if (k == "sweeps")
      o.sweeps = get<bool>(v, k);
    else if (k == "sweep_start")
      o.sweep_start = get<double>(v, k);
    else if (k == "sweep_end")
      o.sweep_end = get<double>(v, k);
    else if (k == "sweep_duration")
      o.sweep_duration = get<double>(v, k);
    else if (k == "sweep_signals")
      o.sweep_signals = get<std::vector<std::string>>(v, k);
    else if (k == "mean_chord")
      o.mean_chord = get<double>(v, k);
    else if (k == "seed") {
      // nlohmann stores a literal 4 as unsigned but 4 assigned from int as signed: accept both, >= 0.
      if (!v.is_number_integer() || (!v.is_number_unsigned() && v.get<std::int64_t>() < 0))
        throw OptionError("seed", v.dump(), "must be an integer >= 0");
      o.seed = v.get<std::uint64_t>();
    } else if (k == "allow_unstable")
      o.allow_unstable = get<bool>(v, k);
    else if (k == "description" || k == "comment")
      continue;
    else
      throw OptionError(k, v.dump(), "unknown key of the plant generator configuration");
  }
  o.validate();
  return o;
}

nlohmann::json DatasetGeneratorOptions::toJson() const {
  nlohmann::json j = {{"plant", plant},
                      {"wing", wing},
                      {"typical_section", typical_section},
                      {"speeds", speeds.empty() ? defaultSpeeds() : speeds},
                      {"samples", samples},
                      {"training_signal", training_signal},
                      {"impulse_spacing", impulse_spacing},
                      {"amplitudes", amplitudes},
                      {"impulse_inputs", impulse_inputs},
                      {"gramian_samples", gramian_samples},
                      {"initial_state_directions", initial_state_directions},
                      {"initial_state_amplitude", initial_state_amplitude},
                      {"adjoint_runs", adjoint_runs},
                      {"validation", validation},
                      {"s1_speeds", s1_speeds},
                      {"sweeps", sweeps},
                      {"sweep_start", sweep_start},
                      {"sweep_end", sweep_end},
                      {"sweep_duration", sweep_duration},
                      {"sweep_signals", sweep_signals},
                      {"mean_chord", mean_chord},
                      {"seed", seed},
                      {"allow_unstable", allow_unstable}};
  if (dt > 0.0) j["dt"] = dt;  // absent: the plant's own sample time
  return j;
}

std::string DatasetGeneratorResult::summary() const {
  std::ostringstream s;
  s << dataset.points.size() << " grid points, n_x = " << dataset.nx() << ", " << dataset.sweeps.size()
    << " sweeps";
  if (!points.empty()) {
    double rmax = 0.0, dmax = 0.0, imax = 0.0;
    for (auto& p : points) {
      rmax = std::max(rmax, p.spectral_radius);
      dmax = std::max(dmax, p.impulse_decay);
      imax = std::max(imax, p.initial_state_decay);
    }
    s << "; max spectral radius " << rmax << ", impulse runs decayed to " << dmax
      << " of their peak, initial-state runs to " << imax;
  }
  for (auto& w : warnings) s << "\nwarning: " << w.message;
  return s.str();
}

DatasetGeneratorResult generateDataset(const DatasetGeneratorOptions& opt, const Progress& progress) {
  opt.validate();
  // One OpenBLAS thread while the OpenMP loop over speeds runs: its workers would only spin against
  // the OpenMP workers (measured 0.3 s user + 0.2 s system of ~3.9 s CPU for the default set), and
  // the small GEMMs (POD directions) become independent of OpenBLAS's own threading.
  const SerialBlas serial_blas;
  DatasetGeneratorResult res;
  const auto t0 = std::chrono::steady_clock::now();
  const PlantFamily fam = family(opt);
  const std::vector<double> speeds = opt.speeds.empty() ? defaultSpeeds() : opt.speeds;
  const Eigen::VectorXd amp = amplitudesFor(opt, fam);
  const std::vector<int> imp = impulseChannels(opt, fam);
  const double cbar = opt.mean_chord > 0.0 ? opt.mean_chord : fam.mean_chord;
  const double dt = fam.dt;
  const int ng = static_cast<int>(speeds.size());
  const Eigen::Index nu = amp.size();

  // Plants at the grid speeds (assembly in parallel), stability check.
  std::vector<std::unique_ptr<FrozenPlant>> plants(static_cast<std::size_t>(ng));
  res.points.resize(static_cast<std::size_t>(ng));
  // core/parallel_for.h carries exceptions out of the OpenMP region with their types: a plant that
  // cannot be built at a speed is an option error naming it, a numerical failure stays numerical.
  parallelFor(static_cast<std::size_t>(ng), [&](std::size_t j) {
    try {
      plants[j] = makePlant(opt, speeds[j]);
    } catch (const InputError& e) {
      throw OptionError("speeds[" + std::to_string(j) + "]", num(speeds[j]), e.what());
    }
    res.points[j].speed = speeds[j];
    res.points[j].spectral_radius = plants[j]->spectralRadius();
  });
  res.timings.emplace_back("assembly",
                           std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  for (int j = 0; j < ng; ++j) {
    const double rho = res.points[static_cast<std::size_t>(j)].spectral_radius;
    if (rho > 1.0 + 1e-9) {
      const std::string msg = "the " + fam.name +
                              " plant is unstable at V = " + num(speeds[static_cast<std::size_t>(j)]) +
                              " m/s (spectral radius " + num(rho) + " > 1: above the flutter speed)";
      if (!opt.allow_unstable)
        throw OptionError("speeds", num(speeds[static_cast<std::size_t>(j)]),
                          msg + "; set allow_unstable = true to generate anyway");
      res.warnings.push_back({"unstable", msg});
    }
  }
  reportProgress(progress, "plants", static_cast<std::size_t>(ng), static_cast<std::size_t>(ng));

  Dataset& d = res.dataset;
  d.dt = dt;
  d.parameter_names = {"V"};
  d.channels.inputs = fam.inputs;
  d.channels.outputs = fam.outputs;
  d.channels.input_units = fam.input_units;
  d.channels.output_units = fam.output_units;
  d.channels.parameter_units = {"m/s"};
  d.channels.states = plants[0]->stateNames();
  d.points.resize(static_cast<std::size_t>(ng));
  const Eigen::Index nx = plants[0]->nx();
  const int ntrain = opt.samples + 1, ngram = opt.gramian_samples + 1;
  const auto t1 = std::chrono::steady_clock::now();
  parallelFor(static_cast<std::size_t>(ng), [&](std::size_t jj) {
    const int j = static_cast<int>(jj);
    {
      const FrozenPlant& p = *plants[static_cast<std::size_t>(j)];
      const double V = speeds[static_cast<std::size_t>(j)];
      const std::uint64_t sj = opt.seed * 1000003u + static_cast<std::uint64_t>(j);
      GridPoint& g = d.points[static_cast<std::size_t>(j)];
      GeneratedPointDiagnostics& diag = res.points[static_cast<std::size_t>(j)];
      char id[16];
      std::snprintf(id, sizeof id, "P%03d", j);
      g.id = id;
      g.rho = Eigen::VectorXd::Constant(1, V);
      g.trim = Trim{Eigen::VectorXd::Zero(nx), Eigen::VectorXd::Zero(nu), Eigen::VectorXd::Zero(p.ny())};
      const Eigen::VectorXd x0 = Eigen::VectorXd::Zero(nx);
      // Runs from known initial states, side by side: training, impulse responses, validation.
      std::vector<Eigen::MatrixXd> U;
      std::vector<Eigen::VectorXd> X0;
      if (opt.training_signal == "impulse") {
        signals::ImpulseSequenceOptions io;
        io.samples = ntrain;
        io.amplitudes.assign(amp.data(), amp.data() + nu);
        io.spacing = opt.impulse_spacing;
        io.seed = sj;
        U.push_back(signals::impulseSequence(io));
      } else {
        signals::RandomHoldOptions ro;
        ro.samples = ntrain;
        ro.amplitudes.assign(amp.data(), amp.data() + nu);
        ro.start_at_zero = true;
        ro.seed = sj;
        U.push_back(signals::randomHold(ro));
      }
      X0.push_back(x0);
      // Impulse responses (docs/design.md §4.1): impulse of amplitude a_c at k = 0 from trim.
      for (int c : imp) {
        // The state consistent with u_0 when the plant sat at trim before (u_{-1} = 0):
        // x_0 = x̄ + R u_0 — otherwise channels that act only through R (α, p, q_r, r: B = 0 there,
        // docs/plant.md V9) would give an identically zero response.
        U.push_back(signals::singleImpulse(static_cast<int>(nu), ngram, c, amp(c), 0));
        Eigen::VectorXd xi(nx);
        p.step(x0, Eigen::VectorXd::Zero(nu), U.back().col(0), xi);
        X0.push_back(xi);
      }
      bool sine = false;
      if (opt.validation) {
        const double fr = signals::reducedFrequency(V, cbar);
        for (double vs : opt.s1_speeds)
          if (!sine && std::abs(vs - V) < 1e-9 * V) {
            sine = true;
            U.push_back(seedSine(amp, fr, ntrain, dt));
            X0.push_back(x0);
          }
        U.push_back(prbs9(amp, ntrain, opt.seed));
        X0.push_back(x0);
      }
      Eigen::MatrixXd X0m(nx, static_cast<Eigen::Index>(X0.size()));
      for (std::size_t i = 0; i < X0.size(); ++i) X0m.col(static_cast<Eigen::Index>(i)) = X0[i];
      std::vector<Trajectory> fwd = runBatch(p, U, X0m);
      U.clear();
      std::size_t next = 0;
      Trajectory tr = std::move(fwd[next++]);
      tr.name = "train";
      tr.role = RunRole::training;
      g.runs.push_back(std::move(tr));
      for (int c : imp) {
        Trajectory t = std::move(fwd[next++]);
        t.name = "impulse_" + fam.inputs[static_cast<std::size_t>(c)];
        t.role = RunRole::impulse;
        t.channel = c;
        t.amplitude = amp(c);
        diag.impulse_decay = std::max(diag.impulse_decay, decayRatio(t));
        g.runs.push_back(std::move(t));
      }
      // Initial-state perturbations along POD directions of the training states (docs/design.md §4.3).
      if (opt.initial_state_directions > 0) {
        const Eigen::MatrixXd& X = g.runs.front().x;
        const Eigen::MatrixXd Dir =
            podDirections(X.leftCols(X.cols() - 1), opt.initial_state_directions, sj ^ 0x9e3779b97f4a7c15ull);
        const double c =
            opt.initial_state_amplitude > 0.0 ? opt.initial_state_amplitude : X.colwise().norm().maxCoeff();
        const std::vector<Eigen::MatrixXd> U0(static_cast<std::size_t>(Dir.cols()),
                                              Eigen::MatrixXd::Zero(nu, ngram));
        std::vector<Trajectory> ini = runBatch(p, U0, c * Dir);
        for (Eigen::Index l = 0; l < Dir.cols(); ++l) {
          Trajectory t = std::move(ini[static_cast<std::size_t>(l)]);
          char nm[32];
          std::snprintf(nm, sizeof nm, "initial_%02d", static_cast<int>(l));
          t.name = nm;
          t.role = RunRole::initial_state;
          t.channel = static_cast<int>(l);
          t.amplitude = c;
          diag.initial_state_decay = std::max(diag.initial_state_decay, decayRatio(t));
          g.runs.push_back(std::move(t));
        }
      }
      // Adjoint runs (docs/design.md §4.2): p_0 = Cᵀ e_j, p_{k+1} = Aᵀ p_k by the plant's adjoint step (the
      // wing: structured step transposed, no dense operator), all outputs side by side — the
      // observability factor of every output at full rank (initial-state runs give rank ≤ p).
      if (opt.adjoint_runs) {
        Eigen::MatrixXd P = p.outputMatrix().transpose(), Pn(nx, P.cols());
        std::vector<Trajectory> adj(static_cast<std::size_t>(P.cols()));
        for (Eigen::Index jy = 0; jy < P.cols(); ++jy) {
          Trajectory& t = adj[static_cast<std::size_t>(jy)];
          t.name = "adjoint_" + fam.outputs[static_cast<std::size_t>(jy)];
          t.role = RunRole::adjoint;
          t.channel = static_cast<int>(jy);
          t.amplitude = 1.0;
          t.x.resize(nx, ngram);
          prefault(t.x);
          t.u = Eigen::MatrixXd::Zero(nu, ngram);
          t.y = Eigen::MatrixXd::Zero(P.cols(), ngram);
        }
        for (int k = 0; k < ngram; ++k) {
          for (Eigen::Index jy = 0; jy < P.cols(); ++jy)
            adj[static_cast<std::size_t>(jy)].x.col(k) = P.col(jy);
          if (k + 1 < ngram) {
            p.adjointStepBatch(P, Pn);
            P.swap(Pn);
          }
        }
        for (auto& t : adj) g.runs.push_back(std::move(t));
      }
      if (opt.validation) {
        if (sine) {
          Trajectory t = std::move(fwd[next++]);
          t.name = "validation_sine";
          t.role = RunRole::validation;
          g.runs.push_back(std::move(t));
        }
        Trajectory t = std::move(fwd[next++]);
        t.name = "validation_prbs";
        t.role = RunRole::validation;
        g.runs.push_back(std::move(t));
      }
      g.attributes["spectral_radius"] = num(diag.spectral_radius);
      g.attributes["impulse_decay"] = num(diag.impulse_decay);
      for (auto& [k, v] : p.pointInfo()) g.attributes[k] = num(v);
    }
  });
  res.timings.emplace_back("point runs",
                           std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count());
  reportProgress(progress, "points", static_cast<std::size_t>(ng), static_cast<std::size_t>(ng));
  for (auto& pd : res.points)
    if (pd.impulse_decay > 1e-3)
      res.warnings.push_back({"not_decayed", "impulse responses at V = " + num(pd.speed) + " m/s end at " +
                                                 num(pd.impulse_decay) +
                                                 " of their peak (> 1e-3); raise gramian_samples"});

  // Speed-ramp sweeps: the plant at V(t), linear interpolation between the bracketing grid plants.
  if (opt.sweeps && !opt.sweep_signals.empty()) {
    const auto t2 = std::chrono::steady_clock::now();
    const double vlo = std::min(opt.sweep_start, opt.sweep_end),
                 vhi = std::max(opt.sweep_start, opt.sweep_end);
    if (vlo < speeds.front() - 1e-9 || vhi > speeds.back() + 1e-9)
      throw OptionError("sweep_start/sweep_end", num(opt.sweep_start) + ".." + num(opt.sweep_end),
                        "the sweep must lie inside the speed grid [" + num(speeds.front()) + ", " +
                            num(speeds.back()) + "]");
    const int T = static_cast<int>(std::lround(opt.sweep_duration / dt));
    const double fr = signals::reducedFrequency(vlo, cbar);  // authors' code: f_r at the lowest speed
    std::vector<Trajectory> sw(opt.sweep_signals.size());
    parallelFor(sw.size(), [&](std::size_t si) {
      const int s = static_cast<int>(si);
      {
        const std::string& kind = opt.sweep_signals[static_cast<std::size_t>(s)];
        const Eigen::MatrixXd U = kind == "sine"    ? seedSine(amp, fr, T + 1, dt)
                                  : kind == "chirp" ? seedChirp(amp, fr, T + 1, dt)
                                                    : prbs9(amp, T + 1, opt.seed);
        Trajectory& t = sw[static_cast<std::size_t>(s)];
        t.name = "ramp_" + kind;
        t.role = RunRole::validation;
        t.u = U;
        t.rho.resize(1, T + 1);
        t.x.resize(nx, T + 1);
        prefault(t.x);
        t.y.resize(plants[0]->ny(), T + 1);
        t.x.col(0).setZero();
        Eigen::VectorXd xa(nx), xb(nx);
        for (int k = 0; k <= T; ++k) {
          const double V = opt.sweep_start + (opt.sweep_end - opt.sweep_start) * k / T;
          t.rho(0, k) = V;
          int jb = 1;
          while (jb < ng - 1 && speeds[static_cast<std::size_t>(jb)] < V) ++jb;
          const int ja = ng > 1 ? jb - 1 : 0;
          jb = ng > 1 ? jb : 0;
          const double w = ng > 1 ? std::clamp((V - speeds[static_cast<std::size_t>(ja)]) /
                                                   (speeds[static_cast<std::size_t>(jb)] -
                                                    speeds[static_cast<std::size_t>(ja)]),
                                               0.0, 1.0)
                                  : 0.0;
          const FrozenPlant &pa = *plants[static_cast<std::size_t>(ja)],
                            &pb = *plants[static_cast<std::size_t>(jb)];
          const int k1 = std::min(k + 1, T);
          t.y.col(k) = (1.0 - w) * pa.output(t.x.col(k), U.col(k), U.col(k1)) +
                       w * pb.output(t.x.col(k), U.col(k), U.col(k1));
          if (k < T) {
            pa.step(t.x.col(k), U.col(k), U.col(k + 1), xa);
            pb.step(t.x.col(k), U.col(k), U.col(k + 1), xb);
            t.x.col(k + 1) = (1.0 - w) * xa + w * xb;
          }
        }
      }
    });
    d.sweeps = std::move(sw);
    res.timings.emplace_back("sweeps",
                             std::chrono::duration<double>(std::chrono::steady_clock::now() - t2).count());
  }
  d.attributes["created_by"] = "snaprom plant generate";
  d.attributes["plant"] = fam.name;
  d.attributes["plant_config"] = fam.config_json;
  DatasetGeneratorOptions effective = opt;  // record the resolved amplitudes, not just the overrides
  effective.amplitudes = nlohmann::json::object();
  for (std::size_t c = 0; c < fam.inputs.size(); ++c)
    effective.amplitudes[fam.inputs[c]] = amp(static_cast<Eigen::Index>(c));
  d.attributes["generator_options"] = effective.toJson().dump();
  d.attributes["sweep_scheduling"] =
      "plant at V(t): linear interpolation in V of the two bracketing frozen grid plants, "
      "x_{k+1} = sum_j w_j(V_k)(A_j x_k + B_j u_k + R_j u_{k+1}), y_k = sum_j w_j(V_k)(C_j x_k + D_j u_k); "
      "deviation states, trim change not included";
  d.attributes["signals"] = "train: random-order impulse sequence (+/-a per channel, one every " +
                            std::to_string(opt.impulse_spacing) +
                            " samples from sample 29); impulse_*: a at k=0; initial_*: x0 = c d_l along POD "
                            "directions of the training "
                            "states; validation_sine / ramp_sine: seed 003 sines (channels 0,2,4 at "
                            "f_r/(5pi), f_r/(10pi), f_r/(20pi) Hz, "
                            "f_r = V/c with c = " +
                            num(cbar) +
                            " m; ramps use f_r at the lowest speed); ramp_chirp: f_r/(50pi) -> "
                            "2f_r/(15pi) Hz on all channels; *_prbs: PRBS-9 on all channels";
  d.attributes["generated_at"] = timestamp();
  return res;
}

namespace {

DatasetGeneratorOptions generatorOptionsOf(const Dataset& d) {
  const auto it = d.attributes.find("generator_options");
  if (it == d.attributes.end())
    throw InputError(
        "dataset has no 'generator_options' root attribute: it was not written by snaprom plant generate");
  DatasetGeneratorOptions o;
  try {
    o = DatasetGeneratorOptions::fromJson(nlohmann::json::parse(it->second));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(std::string("dataset attribute generator_options is not valid JSON: ") + e.what());
  }
  return o;
}

LinearModel linearModelOf(const FrozenPlant& p) {
  const PlantMatrices m = p.explicitOperators();
  LinearModel lm;
  lm.A = m.A;
  lm.B = m.B;
  lm.R = m.R;
  lm.C = m.C;
  lm.D = m.D;
  lm.P = m.P;
  return lm;
}

}  // namespace

LinearModel plantLinearModel(const Dataset& d, double speed) {
  return linearModelOf(*makePlant(generatorOptionsOf(d), speed));
}

void addLinearModels(Dataset& d, const Progress& progress) {
  const DatasetGeneratorOptions o = generatorOptionsOf(d);
  const int n = static_cast<int>(d.points.size());
  const SerialBlas serial_blas;  // as above
  std::size_t done = 0;
  parallelFor(static_cast<std::size_t>(n), [&](std::size_t j) {
    GridPoint& g = d.points[j];
    {
      if (g.rho.size() != 1)
        throw InputError("points/" + g.id + ": rho has " + std::to_string(g.rho.size()) +
                         " entries, expected 1 (V)");
      LinearModel lm = linearModelOf(*makePlant(o, g.rho(0)));
      if (d.nx() > 0 && lm.A.rows() != d.nx())
        throw InputError("points/" + g.id + ": plant n_x = " + std::to_string(lm.A.rows()) +
                         ", dataset n_x = " + std::to_string(d.nx()));
      g.model = std::move(lm);
    }
#pragma omp critical
    reportProgress(progress, "operators", ++done, static_cast<std::size_t>(n));
  });
}

}  // namespace snaprom
