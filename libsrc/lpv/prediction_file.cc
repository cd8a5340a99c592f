#include "lpv/prediction_file.h"

#include "io/atomic_file.h"
#include "io/detail/h5.h"

namespace snaprom {

void writePredictionFile(const PredictionFileContent& c, const std::string& path,
                         const std::vector<std::string>& inputs) {
  AtomicFile out(path, inputs);
  {
    h5::File f = h5::File::create(out.tempPath());
    const h5::Group root = f.root();
    root.setAttribute("format", "snaprom-prediction");
    root.setAttribute("version", 1);
    root.setAttribute("model", c.model);
    root.setAttribute("input", c.input);
    root.setAttribute("run", c.run);
    root.setAttribute("method", c.method);
    root.setAttribute("dt", c.dt);
    root.setAttribute("created_by", c.created_by);
    root.writeMatrix("y", c.y, h5::Layout::time_major);
    root.writeMatrix("u", c.u, h5::Layout::time_major);
    root.writeMatrix("rho", c.rho, h5::Layout::time_major);
    if (c.z.size() > 0) root.writeMatrix("z", c.z, h5::Layout::time_major);
    if (c.x.size() > 0) root.writeMatrix("x", c.x, h5::Layout::time_major);
    if (c.error_percent) root.setAttribute("error_percent", *c.error_percent);
    if (c.error_percent_absolute) root.setAttribute("error_percent_absolute", *c.error_percent_absolute);
    f.close();
  }
  out.commit();
}

}  // namespace snaprom
