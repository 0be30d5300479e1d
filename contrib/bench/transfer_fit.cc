// Micro-benchmark of the per-vertex least-squares solve of the Gauss → node
// smoothing (pfem_cut::transfer::solve_e0, include/pfem_cut/pfem/small_dense_solve.h): A y = e_0 for the
// (dim+1)x(dim+1) JxW-weighted moment matrix A of a vertex patch, by the
// hand-written Gaussian elimination with partial pivoting of transfer.cc
// and by Eigen's fixed-size PartialPivLU and LDLT. Prints, per size, the
// time per solve (single thread) and how many of the solutions differ from
// the hand-written one in any bit (the stored histories depend on these
// bits). Run single-threaded on an idle machine:
//   build-bench/transfer_fit
#include <pfem_cut/pfem/small_dense_solve.h>

#include <Eigen/Dense>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

namespace
{
  /// Moment matrices Σ w φφᵀ, φ = (1, (x_q − x_v)/ℓ), of random patches.
  template <int n>
  std::vector<std::array<std::array<double, n>, n>>
  patch_matrices(unsigned int count)
  {
    std::mt19937                           rng(42);
    std::uniform_real_distribution<double> u(-1.0, 1.0), w(0.1, 1.0);
    std::vector<std::array<std::array<double, n>, n>> out(count);
    for (auto &A : out)
      {
        A = {};
        for (unsigned int q = 0; q < 18; ++q)
          {
            std::array<double, n> phi;
            phi[0] = 1.0;
            for (int d = 1; d < n; ++d)
              phi[d] = u(rng);
            const double wq = w(rng);
            for (int a = 0; a < n; ++a)
              for (int b = 0; b < n; ++b)
                A[a][b] += wq * phi[a] * phi[b];
          }
      }
    return out;
  }

  template <int n>
  void
  run(unsigned int count)
  {
    using Clock      = std::chrono::steady_clock;
    const auto mats  = patch_matrices<n>(count);
    std::vector<std::array<double, n>> y_hand(count), y_lu(count), y_ldlt(count);
    const auto t0 = Clock::now();
    for (unsigned int i = 0; i < count; ++i)
      pfem_cut::transfer::solve_e0<n>(mats[i], y_hand[i]);
    const auto t1 = Clock::now();
    Eigen::Matrix<double, n, 1> e0 = Eigen::Matrix<double, n, 1>::Zero();
    e0[0]                          = 1.0;
    for (unsigned int i = 0; i < count; ++i)
      {
        Eigen::Matrix<double, n, n> A;
        for (int a = 0; a < n; ++a)
          for (int b = 0; b < n; ++b)
            A(a, b) = mats[i][a][b];
        const Eigen::Matrix<double, n, 1> y = A.partialPivLu().solve(e0);
        for (int a = 0; a < n; ++a)
          y_lu[i][a] = y[a];
      }
    const auto t2 = Clock::now();
    for (unsigned int i = 0; i < count; ++i)
      {
        Eigen::Matrix<double, n, n> A;
        for (int a = 0; a < n; ++a)
          for (int b = 0; b < n; ++b)
            A(a, b) = mats[i][a][b];
        const Eigen::Matrix<double, n, 1> y = A.ldlt().solve(e0);
        for (int a = 0; a < n; ++a)
          y_ldlt[i][a] = y[a];
      }
    const auto t3 = Clock::now();
    unsigned int differ_lu = 0, differ_ldlt = 0;
    for (unsigned int i = 0; i < count; ++i)
      {
        differ_lu += std::memcmp(y_hand[i].data(), y_lu[i].data(), sizeof(y_hand[i])) != 0;
        differ_ldlt += std::memcmp(y_hand[i].data(), y_ldlt[i].data(), sizeof(y_hand[i])) != 0;
      }
    auto ns = [count](auto a, auto b) { return std::chrono::duration<double, std::nano>(b - a).count() / count; };
    std::printf("%dx%d: hand-written %.1f ns, Eigen PartialPivLU %.1f ns (%u of %u differ in some bit), "
                "Eigen LDLT %.1f ns (%u differ)\n",
                n, n, ns(t0, t1), ns(t1, t2), differ_lu, count, ns(t2, t3), differ_ldlt);
  }
} // namespace

int
main()
{
  run<3>(1000000);
  run<4>(1000000);
  return 0;
}
