#include "rom/admdc_bank_file.h"

#include "core/error.h"

namespace snaprom {

bool isBankMethod(const std::string& method) {
  return method == "admdc" || method == "dmdc";
}

ModelFileContent bankContent(const AdmdcFit& fit, bool with_basis) {
  ModelFileContent c;
  c.lpv = fit.model;
  c.order = fit.bank.order;
  for (std::size_t j = 0; j < fit.bank.members.size(); ++j) {
    const DmdcLocal& m = fit.bank.members[j];
    ModelBankEntry e;
    e.id = c.lpv.pointId(static_cast<Eigen::Index>(j));
    e.rho = fit.bank.grid.point(static_cast<Eigen::Index>(j));
    if (with_basis) e.arrays["Uhat"] = m.Uhat;
    e.arrays["Atilde"] = m.model.F;
    e.arrays["Btilde"] = m.model.G;
    if (m.model.L.size() > 0) e.arrays["Ltilde"] = m.model.L;
    e.arrays["H"] = m.model.H;
    e.arrays["D"] = m.model.D;
    if (m.model.P.size() > 0) e.arrays["P"] = m.model.P;
    e.attributes["truncation_rank"] = m.truncation_rank;
    c.bank.push_back(std::move(e));
  }
  return c;
}

AdmdcBank bankFromContent(const ModelFileContent& c, const std::string& file) {
  if (!c.hasLpv() || c.bank.size() != c.lpv.points.size())
    throw FileError(file, "bank",
                    "a " + c.lpv.method + " model needs /points and /bank groups for every grid point");
  AdmdcBank b;
  b.grid = c.lpv.grid;
  b.order = c.effectiveOrder();
  b.algebraic = c.lpv.algebraic();
  for (std::size_t j = 0; j < c.bank.size(); ++j) {
    DmdcLocal m;
    m.model = c.lpv.points[j];
    const auto it = c.bank[j].arrays.find("Uhat");
    m.Uhat = it != c.bank[j].arrays.end() ? it->second : Eigen::MatrixXd(0, m.model.nz());
    m.order = b.order;
    const auto tr = c.bank[j].attributes.find("truncation_rank");
    if (tr != c.bank[j].attributes.end()) m.truncation_rank = static_cast<int>(tr->second);
    b.members.push_back(std::move(m));
  }
  return b;
}

}  // namespace snaprom
