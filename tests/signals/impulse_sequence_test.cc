// Random-order impulse sequences: the seed authors' protocol (flexwing-naca6418/README.md).
#include "signals/impulse_sequence.h"

#include <gtest/gtest.h>

#include <map>

#include "core/error.h"

namespace snaprom::signals {
namespace {

ImpulseSequenceOptions authorsProtocol(std::uint64_t seed) {
  ImpulseSequenceOptions o;
  o.samples = 500;
  o.amplitudes = {8.0 * M_PI / 180.0, M_PI / 6, M_PI / 6, M_PI / 6, 1.0, 1.0};
  o.seed = seed;
  return o;
}

TEST(ImpulseSequence, EachChannelGetsPlusAndMinusOnceEvery30Samples) {
  std::vector<ImpulseEvent> ev;
  const auto o = authorsProtocol(7);
  const Eigen::MatrixXd u = impulseSequence(o, &ev);
  ASSERT_EQ(u.rows(), 6);
  ASSERT_EQ(u.cols(), 500);
  ASSERT_EQ(ev.size(), 12u);
  std::map<int, std::pair<int, int>> signs;  // channel -> (#plus, #minus)
  for (std::size_t i = 0; i < ev.size(); ++i) {
    EXPECT_EQ(ev[i].sample, 29 + 30 * static_cast<int>(i));  // same placement as the authors' CSV
    EXPECT_EQ(std::abs(ev[i].value), o.amplitudes[static_cast<std::size_t>(ev[i].channel)]);
    (ev[i].value > 0 ? signs[ev[i].channel].first : signs[ev[i].channel].second)++;
  }
  for (int c = 0; c < 6; ++c) {
    EXPECT_EQ(signs[c].first, 1) << c;
    EXPECT_EQ(signs[c].second, 1) << c;
  }
  // Zero elsewhere: exactly 12 non-zeros, one per impulse column.
  EXPECT_EQ((u.array() != 0.0).count(), 12);
  for (int k = 0; k < 500; ++k) EXPECT_LE((u.col(k).array() != 0.0).count(), 1);
}

TEST(ImpulseSequence, SeededAndOrderDependsOnSeed) {
  const Eigen::MatrixXd a = impulseSequence(authorsProtocol(11));
  const Eigen::MatrixXd b = impulseSequence(authorsProtocol(11));
  EXPECT_EQ((a - b).cwiseAbs().maxCoeff(), 0.0);
  int differing = 0;
  for (std::uint64_t s = 12; s < 22; ++s)
    differing += (impulseSequence(authorsProtocol(s)) - a).cwiseAbs().maxCoeff() > 0;
  EXPECT_GE(differing, 9);  // 12!/2^6 orders: a repeat among 10 seeds would indicate a broken shuffle
}

TEST(ImpulseSequence, AllOrdersReachable) {
  // With 2 channels there are 4!/(1) = 24 sequences; 400 seeds should hit all of them.
  std::map<std::vector<double>, int> seen;
  for (std::uint64_t s = 0; s < 400; ++s) {
    ImpulseSequenceOptions o;
    o.samples = 200;
    o.amplitudes = {1.0, 2.0};
    o.seed = s;
    std::vector<ImpulseEvent> ev;
    impulseSequence(o, &ev);
    std::vector<double> key;
    for (auto& e : ev) key.push_back(e.value);
    seen[key]++;
  }
  EXPECT_EQ(seen.size(), 24u);
}

TEST(ImpulseSequence, BadOptionsNameTheField) {
  auto o = authorsProtocol(1);
  o.samples = 359;  // last impulse at 29 + 11·30 = 359
  try {
    impulseSequence(o);
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find("samples"), std::string::npos) << e.what();
  }
  o = authorsProtocol(1);
  o.amplitudes[2] = -1.0;
  EXPECT_THROW(impulseSequence(o), OptionError);
  o = authorsProtocol(1);
  o.spacing = 0;
  EXPECT_THROW(impulseSequence(o), OptionError);
  EXPECT_THROW(singleImpulse(6, 10, 6, 1.0), OptionError);
  const Eigen::MatrixXd s = singleImpulse(3, 10, 1, 0.5);
  EXPECT_EQ(s(1, 0), 0.5);
  EXPECT_EQ(s.cwiseAbs().sum(), 0.5);
}

}  // namespace
}  // namespace snaprom::signals
