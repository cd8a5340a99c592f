#include "studies/mpc_run_files.h"

#include <algorithm>
#include <iomanip>
#include <sstream>
#include <vector>

#include "io/atomic_file.h"
#include "io/detail/h5.h"
#include "report/report_writer.h"
#include "report/svg_plot.h"

namespace snaprom {
namespace {

report::Series series(const std::string& label, const Eigen::RowVectorXd& t, const Eigen::RowVectorXd& v,
                      const std::string& color, bool dashed = false) {
  report::Series s;
  s.label = label;
  s.color = color;
  s.dashed = dashed;
  const Eigen::Index stride = std::max<Eigen::Index>(1, t.size() / 1500);
  for (Eigen::Index k = 0; k < t.size(); k += stride) {
    s.x.push_back(t(k));
    s.y.push_back(v(k));
  }
  return s;
}

}  // namespace

nlohmann::json mpcRunSummary(const MpcCase& c, const ClosedLoopResult& res, const ClosedLoopResult* ref,
                             const MpcRunRecord& m) {
  nlohmann::json j = loopJson(res);
  j.update(
      {{"case", c.options.case_name},
       {"model", m.model_file},
       {"method", m.method},
       {"order", m.order},
       {"bank_members", m.bank_members},
       {"median_estimator_ms", m.estimate_ms},
       {"input_scale_rad_per_unit", c.s_F},
       {"output_scale", c.amp},
       {"J_CL_note", "normalised output (÷ output_scale) and input (÷ input_scale) units"},
       {"backend", c.options.backend},
       {"preset", c.options.preset},
       {"horizon", c.tuning.horizon},
       {"known_schedule", c.tuning.known_schedule},
       {"disturbance", toString(c.tuning.disturbance)},
       {"applied_residual", c.tuning.applied_residual},
       {"disturbance_gain", c.tuning.disturbance_gain},
       {"weights", {{"N", c.N_weight}, {"M", c.tuning.input_weight}, {"M_delta", c.tuning.rate_weight}}}});
  if (ref) {
    j["J_CL_exact"] = ref->J_CL;
    j["factor_vs_exact"] = res.J_CL / ref->J_CL;
    j["median_step_ms_exact"] = ref->median_step_ms;
    j["tracking_rms_exact"] = ref->tracking_rms(0);
  }
  return j;
}

void writeMpcRunFiles(const std::string& base, const MpcCase& c, const ClosedLoopResult& res,
                      const ClosedLoopResult* ref, const MpcRunRecord& m) {
  const int fs = c.fs, tracked = c.tracked;
  const double s_F = c.s_F;
  const ClosedLoopScenario& sc = c.scenario;
  const Eigen::Index T = sc.rho.size() - 1;
  const Eigen::RowVectorXd& t = c.t;
  {
    std::ostringstream csv;
    csv << "t,V,alpha_disturbance,Fs_norm,y,reference,y_predicted,step_ms";
    if (ref) csv << ",Fs_norm_exact,y_exact,step_ms_exact";
    csv << "\n" << std::setprecision(10);
    for (Eigen::Index k = 0; k <= T; ++k) {
      csv << t(k) << "," << sc.rho(k) << "," << sc.inputs(0, k) << "," << res.u(fs, k) / s_F << ","
          << res.y(tracked, k) << "," << sc.reference(0, k) << "," << res.predicted(0, k) << ","
          << res.step_ms(k);
      if (ref) csv << "," << ref->u(fs, k) / s_F << "," << ref->y(tracked, k) << "," << ref->step_ms(k);
      csv << "\n";
    }
    report::writeFileAtomic(base + ".csv", csv.str());
  }
  {
    AtomicFile out(base + ".h5", {m.model_file});
    h5::File f = h5::File::create(out.tempPath());
    auto root = f.root();
    root.setAttribute("format", "snaprom-mpc");
    root.setAttribute("case", c.options.case_name);
    root.setAttribute("model", m.model_file);
    auto write = [&](const std::string& g, const ClosedLoopResult& r) {
      auto grp = root.createGroup(g);
      grp.writeMatrix("y", r.y, h5::Layout::time_major);
      grp.writeMatrix("u", r.u, h5::Layout::time_major);
      grp.writeMatrix("reference", r.reference, h5::Layout::time_major);
      grp.writeMatrix("step_ms", r.step_ms, h5::Layout::time_major);
      grp.setAttribute("J_CL", r.J_CL);
    };
    root.writeMatrix("t", t, h5::Layout::time_major);
    root.writeMatrix("rho", sc.rho, h5::Layout::time_major);
    write("model", res);
    if (ref) write("exact", *ref);
    f.close();
    out.commit();
  }
  {
    const double ys = c.amp;
    std::vector<report::Series> yp = {series("reference", t, sc.reference.row(0) / ys, "#000000"),
                                      series(m.method, t, res.y.row(tracked) / ys, report::paletteColor(0))};
    std::vector<report::Series> up = {series(m.method, t, res.u.row(fs) / s_F, report::paletteColor(0))};
    if (ref) {
      yp.push_back(series("exact", t, ref->y.row(tracked) / ys, report::paletteColor(1), true));
      up.push_back(series("exact", t, ref->u.row(fs) / s_F, report::paletteColor(1), true));
    }
    report::PlotOptions po;
    po.width = 900;
    po.height = 320;
    po.xlabel = "t (s)";
    po.title = c.options.case_name + " tracking, " + m.method + " n_z = " + std::to_string(m.order);
    po.ylabel = std::string(c.lift ? "delta C_L" : "eta_1") + " / y_s";
    report::writeFileAtomic(base + ".svg", report::linePlot(yp, po));
    po.title = "F_s (normalised, |F_s| <= 3)";
    po.ylabel = "F_s / s_F";
    report::writeFileAtomic(base + "_input.svg", report::linePlot(up, po));
  }
  report::writeFileAtomic(base + "_summary.json", mpcRunSummary(c, res, ref, m).dump(2) + "\n");
}

}  // namespace snaprom
