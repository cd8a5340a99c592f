#include "solvers/wing_config.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.h"
#include "core/memory_budget.h"

namespace snaprom {

namespace {

std::string str(double v) {
  std::ostringstream os;
  os.precision(12);
  os << v;
  return os.str();
}

void positive(const char* field, double v) {
  if (!(v > 0.0) || !std::isfinite(v)) throw OptionError(field, str(v), "must be a finite value > 0");
}
void atLeast(const char* field, int v, int lo) {
  if (v < lo) throw OptionError(field, std::to_string(v), "must be >= " + std::to_string(lo));
}

}  // namespace

void WingConfig::validate() const {
  positive("chord", chord);
  positive("semi_span", semi_span);
  atLeast("chord_panels", chord_panels, 1);
  atLeast("span_panels", span_panels, 1);
  atLeast("wake_rows", wake_rows, far_last ? 2 : 1);
  // The aerodynamic operators are dense n_x × n_x (a handful of them, 4 counted): refuse sizes this
  // machine cannot hold before building the lattice.
  {
    const double nx = 6.0 * modes + 2.0 * span_panels * (double(chord_panels) + double(wake_rows)) + 3.0;
    checkMemoryEstimate(4.0 * doubleArrayBytes(nx, nx), "wing configuration",
                        "n_x = " + str(nx) + " states from chord_panels = " + std::to_string(chord_panels) +
                            ", span_panels = " + std::to_string(span_panels) + ", wake_rows = " +
                            std::to_string(wake_rows) + "; four dense n_x x n_x operators");
  }
  if (!(shed_offset >= 0.0 && shed_offset < 1.0))
    throw OptionError("shed_offset", str(shed_offset), "must lie in [0, 1)");
  positive("far_length", far_length);
  atLeast("modes", modes, 0);
  atLeast("ritz_bending", ritz_bending, 1);
  atLeast("ritz_torsion", ritz_torsion, 1);
  if (modes > ritz_bending + ritz_torsion)
    throw OptionError(
        "modes", std::to_string(modes),
        "must not exceed ritz_bending + ritz_torsion = " + std::to_string(ritz_bending + ritz_torsion));
  if (ritz_bending > 20) throw OptionError("ritz_bending", std::to_string(ritz_bending), "must be <= 20");
  atLeast("quadrature_points", quadrature_points, 16);
  if (modes > 0) {
    positive("EI", EI);
    positive("GJ", GJ);
    positive("mass", mass);
    positive("pitch_inertia", pitch_inertia);
  }
  if (!(damping_ratio >= 0.0 && damping_ratio < 1.0))
    throw OptionError("damping_ratio", str(damping_ratio), "must lie in [0, 1)");
  positive("density", density);
  if (!cfl_one) positive("dt", dt);
  if (!std::isfinite(alpha0_deg) || std::abs(alpha0_deg) >= 90.0)
    throw OptionError("alpha0_deg", str(alpha0_deg), "must be finite with |alpha0_deg| < 90");
  if (!(hinge >= 0.0 && hinge < 1.0)) throw OptionError("hinge", str(hinge), "must lie in [0, 1)");
  if (!(morph_inner >= 0.0 && morph_inner <= morph_outer))
    throw OptionError("morph_inner", str(morph_inner), "must satisfy 0 <= morph_inner <= morph_outer");
  if (!(morph_outer <= 1.0)) throw OptionError("morph_outer", str(morph_outer), "must be <= 1");
  if (!std::isfinite(x_ea)) throw OptionError("x_ea", str(x_ea), "must be finite");
  if (!std::isfinite(x_cg)) throw OptionError("x_cg", str(x_cg), "must be finite");
  if (!std::isfinite(x_ref)) throw OptionError("x_ref", str(x_ref), "must be finite");
}

double WingConfig::sampleTime(double speed) const {
  if (!(speed > 0.0) || !std::isfinite(speed))
    throw OptionError("speed", str(speed), "must be a finite value > 0 (m/s)");
  return cfl_one ? chord / (chord_panels * speed) : dt;
}

#define SNAPROM_WING_FIELDS(X)                                                                               \
  X(chord)                                                                                                   \
  X(semi_span)                                                                                               \
  X(chord_panels) X(span_panels) X(wake_rows) X(cosine_spacing) X(shed_offset) X(far_last) X(far_length)     \
      X(modes) X(ritz_bending) X(ritz_torsion) X(quadrature_points) X(EI) X(GJ) X(mass) X(pitch_inertia)     \
          X(x_ea) X(x_cg) X(damping_ratio) X(density) X(dt) X(cfl_one) X(alpha0_deg) X(hinge) X(morph_inner) \
              X(morph_outer) X(x_ref)

nlohmann::json WingConfig::toJson() const {
  nlohmann::json j;
#define X(f) j[#f] = f;
  SNAPROM_WING_FIELDS(X)
#undef X
  return j;
}

WingConfig WingConfig::fromJson(const nlohmann::json& j) {
  if (!j.is_object()) throw OptionError("wing config", j.dump(), "must be a JSON object");
  WingConfig c;
  const nlohmann::json ref = c.toJson();
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (!ref.contains(it.key())) throw OptionError(it.key(), it.value().dump(), "unknown wing config key");
    const auto& v = it.value();
    const auto& r = ref[it.key()];
    const bool ok = (r.is_boolean() && v.is_boolean()) || (r.is_number_integer() && v.is_number_integer()) ||
                    (r.is_number_float() && v.is_number());
    if (!ok) throw OptionError(it.key(), v.dump(), std::string("must be a ") + r.type_name());
  }
#define X(f) \
  if (j.contains(#f)) j.at(#f).get_to(c.f);
  SNAPROM_WING_FIELDS(X)
#undef X
  c.validate();
  return c;
}

WingConfig WingConfig::load(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw FileError(file, "", "cannot open wing config");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const nlohmann::json::exception& e) {
    throw FileError(file, "", std::string("malformed JSON: ") + e.what());
  }
  try {
    return fromJson(j);
  } catch (const OptionError& e) {
    throw FileError(file, "", e.what());
  }
}

void WingConfig::save(const std::string& file) const {
  const std::string tmp = file + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw FileError(file, "", "cannot write wing config");
    out << toJson().dump(2) << "\n";
    if (!out) throw FileError(file, "", "write failed");
  }
  if (std::rename(tmp.c_str(), file.c_str()) != 0) throw FileError(file, "", "cannot rename temporary file");
}

WingConfig WingConfig::goland(int M, int N) {
  WingConfig c;
  c.chord = 1.8288;
  c.semi_span = 6.096;
  c.chord_panels = M;
  c.span_panels = N;
  c.wake_rows = 10 * M;  // 10 chords at CFL = 1
  c.cfl_one = true;
  c.modes = 4;
  c.ritz_bending = 6;
  c.ritz_torsion = 6;
  c.EI = 9.77e6;
  c.GJ = 0.987e6;
  c.mass = 35.71;
  c.pitch_inertia = 8.64;
  c.x_ea = 0.33;
  c.x_cg = 0.43;
  c.damping_ratio = 0.0;
  c.density = 1.02;
  return c;
}

}  // namespace snaprom
