#pragma once
// The two skinny products of one randomized-SVD power step, Y = A W and Z = Aᵀ Y (A m × n dense,
// W n × l with l ≪ n; Halko, Martinsson, Tropp 2011, Alg. 4.3), fused into one cache-blocked pass
// over A with an AVX-512F register-tiled kernel: for each block A_i of rows, Y_i = A_i W, then
// Z += A_iᵀ Y_i while A_i is still in cache (A is read from memory once for both products).
//
// Why a kernel of our own: the BLAS the project links (OpenBLAS 0.3.21, Haswell AVX2 kernels on
// AMD Zen 5) runs these l ≈ 30 products at about half its square-DGEMM rate, and its AVX2 kernels
// use half the width of the FMA units of CPUs with 512-bit datapaths (bench/README.md, roofline).
//
// Deterministic and independent of the OpenMP thread count: the rows are cut into a fixed number
// of chunks (a function of m, n and l only), each chunk sums its row blocks into its own Z in
// order, and the chunk sums are added in chunk order. Results differ from a BLAS GEMM only by
// round-off (a different summation order).
#include <Eigen/Dense>
#include <vector>

namespace snaprom {

// Buffers reused across calls (W row-major, the chunks' Z accumulators): pass the same one to the
// calls of one computation to avoid first-touch page faults of fresh buffers on every call.
struct SkinnyWorkspace {
  std::vector<double> w, z;
};

// True when the kernel can run here: built for x86-64 with a compiler that has the AVX-512
// intrinsics, and the CPU (and OS) support AVX-512F. Otherwise callers use the BLAS products.
bool skinnyProductsAvailable();

// Y = A W (m × l) and, when Z is non-null, Z = Aᵀ Y (n × l), with Y computed in full double
// precision before it enters Aᵀ Y. Y and Z are resized. Throws InputError on mismatched sizes and
// std::logic_error when !skinnyProductsAvailable().
void skinnyProducts(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& W,
                    Eigen::MatrixXd& Y, Eigen::MatrixXd* Z, SkinnyWorkspace* workspace = nullptr);

}  // namespace snaprom
