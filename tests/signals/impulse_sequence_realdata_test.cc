// The authors' training inputs (../shared/data/flexwing-naca6418/Snapshot_input_V*.csv) follow the
// protocol our impulseSequence() implements: 12 impulses, ±a once per channel, one every 30 samples
// from sample 29, zero elsewhere. Checks the same invariants on their files and on ours.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <sstream>

#include "signals/impulse_sequence.h"
#include "support/test_support.h"

namespace snaprom::signals {
namespace {

Eigen::MatrixXd readCsv(const std::filesystem::path& f) {
  std::ifstream in(f);
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<double> r;
    std::stringstream s(line);
    std::string cell;
    while (std::getline(s, cell, ',')) r.push_back(std::stod(cell));
    if (!r.empty()) rows.push_back(r);
  }
  Eigen::MatrixXd U(rows.front().size(), rows.size());
  for (std::size_t k = 0; k < rows.size(); ++k)
    for (std::size_t c = 0; c < rows[k].size(); ++c)
      U(static_cast<Eigen::Index>(c), static_cast<Eigen::Index>(k)) = rows[k][c];
  return U;
}

void expectProtocol(const Eigen::MatrixXd& U, const std::string& what) {
  std::map<int, std::vector<double>> per_channel;
  int count = 0;
  for (Eigen::Index k = 0; k < U.cols(); ++k)
    for (Eigen::Index c = 0; c < U.rows(); ++c)
      if (U(c, k) != 0.0) {
        EXPECT_EQ((k - 29) % 30, 0) << what << ": impulse at sample " << k;
        EXPECT_EQ((k - 29) / 30, count) << what;
        per_channel[static_cast<int>(c)].push_back(U(c, k));
        ++count;
      }
  EXPECT_EQ(count, 2 * U.rows()) << what;
  for (auto& [c, v] : per_channel) {
    ASSERT_EQ(v.size(), 2u) << what << " channel " << c;
    EXPECT_DOUBLE_EQ(v[0], -v[1]) << what << " channel " << c;
  }
}

TEST(ImpulseSequenceRealData, AuthorsFilesFollowTheProtocol) {
  SNAPROM_REQUIRE_DATA(dir, "flexwing-naca6418");
  for (int V : {30, 32, 34, 36, 38, 40}) {
    const Eigen::MatrixXd U = readCsv(dir / ("Snapshot_input_V" + std::to_string(V) + ".csv"));
    ASSERT_EQ(U.rows(), 6);
    ASSERT_EQ(U.cols(), 500);
    expectProtocol(U, "V" + std::to_string(V));
  }
  // Ours, with the authors' amplitudes in their channel order (F_as, F_s, p, q, r, α): the same invariants.
  ImpulseSequenceOptions o;
  o.samples = 500;
  o.amplitudes = {1.0, 1.0, M_PI / 6, M_PI / 6, M_PI / 6, 8 * M_PI / 180};
  expectProtocol(impulseSequence(o), "impulseSequence");
}

}  // namespace
}  // namespace snaprom::signals
