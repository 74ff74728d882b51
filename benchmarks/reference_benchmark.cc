// The reference workload of the CI benchmark step (benchmarks/ci.py): fixed arithmetic that
// stands for the machine's speed at the moment it runs, so that the other figures can be
// quoted as ratios to it. Shared CI machines differ in clock and load from run to run; a
// figure divided by this one moves with the code, not with the machine. Its mix is genu's:
// dense 12 x 12 double-precision algebra (the mass matrix's Cholesky factor and solve) and a
// loop of independent multiply-adds over arrays that the compiler vectorises (the contact
// kernel's shape).
#include <benchmark/benchmark.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <vector>

namespace {

void BM_ReferenceWorkload(benchmark::State& state) {
  using Matrix12 = Eigen::Matrix<double, 12, 12>;
  using Vector12 = Eigen::Matrix<double, 12, 1>;
  // A fixed symmetric positive definite matrix and right-hand side.
  Matrix12 A;
  for (int i = 0; i < 12; ++i) {
    for (int j = 0; j < 12; ++j) A(i, j) = 1.0 / (1.0 + i + j);
  }
  A += 12.0 * Matrix12::Identity();
  Vector12 b = Vector12::LinSpaced(1.0, 2.0);
  std::vector<double> x(4096), y(4096), z(4096);
  for (size_t i = 0; i < x.size(); ++i) {
    x[i] = 1e-3 * static_cast<double>(i);
    y[i] = 1.0 - 1e-4 * static_cast<double>(i);
  }
  for (auto _ : state) {
    for (int k = 0; k < 200; ++k) {
      Eigen::LLT<Matrix12> llt(A);
      b = llt.solve(b);
      benchmark::DoNotOptimize(b.data());
    }
    for (int k = 0; k < 50; ++k) {
      for (size_t i = 0; i < x.size(); ++i) z[i] = x[i] * y[i] + z[i] * 0.5;
      benchmark::DoNotOptimize(z.data());
    }
  }
}
BENCHMARK(BM_ReferenceWorkload)->MinTime(0.5);

}  // namespace
