// core/parallel_for.h: an exception thrown inside the OpenMP region arrives at the caller as its
// original type and message (not std::terminate, not a wrapper), from the lowest iteration that
// threw, after every iteration ran.
#include "core/parallel_for.h"

#include <gtest/gtest.h>

#include <atomic>
#include <string>
#include <vector>

#include "core/error.h"

namespace snaprom {
namespace {

TEST(ParallelFor, ExceptionsKeepTheirTypeAndTheLowestIterationWins) {
  std::atomic<int> ran{0};
  try {
    parallelFor(100, [&](std::size_t j) {
      ++ran;
      if (j == 70) throw InputError("iteration 70");
      if (j == 30) throw NumericalError("iteration 30");
    });
    ADD_FAILURE() << "nothing thrown";
  } catch (const NumericalError& e) {
    EXPECT_EQ(std::string(e.what()), "iteration 30");
  } catch (...) {
    ADD_FAILURE() << "the exception lost its type";
  }
  EXPECT_EQ(ran.load(), 100);
  EXPECT_THROW(parallelFor(8, [](std::size_t j) {
                 if (j == 5) throw OptionError("field", "1", "rule");
               }),
               OptionError);
  struct Custom {
    int value;
  };
  try {
    parallelFor(4, [](std::size_t j) {
      if (j == 2) throw Custom{42};
    });
    ADD_FAILURE() << "nothing thrown";
  } catch (const Custom& c) {
    EXPECT_EQ(c.value, 42);
  }
}

TEST(ParallelFor, EveryIterationRunsOnce) {
  std::vector<int> hits(257, 0);
  parallelFor(hits.size(), [&](std::size_t j) { hits[j] += 1; });
  for (int h : hits) EXPECT_EQ(h, 1);
  parallelFor(0, [](std::size_t) { FAIL(); });
}

}  // namespace
}  // namespace snaprom
