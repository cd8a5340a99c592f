// core/communicator.h without MPI: the even row split covers every row once with sizes differing by at
// most one (the first n mod P ranks hold one more), and the serial communicator's collectives are the
// identity (one process).
#include "core/communicator.h"

#include <gtest/gtest.h>

namespace snaprom {
namespace {

TEST(Communicator, EvenRowBlocksPartitionTheRows) {
  for (Eigen::Index n : {1, 7, 31, 76, 1000}) {
    for (int P = 1; P <= 9 && P <= n; ++P) {
      Eigen::Index next = 0, lo = n, hi = 0;
      for (int p = 0; p < P; ++p) {
        const RowBlock b = evenRowBlock(n, p, P);
        EXPECT_EQ(b.first, next) << "n = " << n << ", P = " << P << ", rank " << p;
        next += b.count;
        lo = std::min(lo, b.count);
        hi = std::max(hi, b.count);
        EXPECT_EQ(b.count, n / P + (p < n % P ? 1 : 0));
      }
      EXPECT_EQ(next, n);
      EXPECT_LE(hi - lo, 1);
      EXPECT_GE(lo, 1);
    }
  }
}

TEST(Communicator, SerialCollectivesAreTheIdentity) {
  const SerialCommunicator c;
  EXPECT_EQ(c.rank(), 0);
  EXPECT_EQ(c.size(), 1);
  EXPECT_FALSE(c.distributed());
  Eigen::MatrixXd A = Eigen::MatrixXd::Random(3, 4);
  const Eigen::MatrixXd A0 = A;
  c.allreduceSum(A);
  EXPECT_TRUE(A == A0);
  EXPECT_TRUE(c.gatherRows(A, 0) == A0);
  EXPECT_TRUE(c.allgatherRows(A) == A0);
  EXPECT_EQ(c.agree(""), "");
  EXPECT_EQ(c.agree("bad file"), "bad file");
  // Outside an MPI session the world is serial.
  EXPECT_FALSE(worldCommunicator().distributed());
  EXPECT_EQ(worldCommunicator().size(), 1);
}

}  // namespace
}  // namespace snaprom
