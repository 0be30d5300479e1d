// The check-and-count helpers shared by the C++ tests: every check prints
// one line (what, ok/FAIL, value, reference, tolerance), and the test's exit
// code is non-zero if any check failed.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>

namespace test_checks
{
  inline int failures = 0;

  inline void
  check(bool ok, const std::string &what, double value, double reference, double tol)
  {
    std::printf("%-64s %s value %.12g ref %.12g (tol %.1e)\n", what.c_str(), ok ? "ok  " : "FAIL", value, reference,
                tol);
    if (!ok)
      ++failures;
  }

  /// Deterministic pseudo-random numbers in [-0.5, 0.5): a 64-bit linear
  /// congruential generator, the same sequence on every machine.
  class PseudoRandom
  {
  public:
    explicit PseudoRandom(std::uint64_t seed)
      : state(seed)
    {}
    double
    operator()()
    {
      state = state * 6364136223846793005ULL + 1442695040888963407ULL;
      return double(state >> 11) / double(1ULL << 53) - 0.5;
    }

  private:
    std::uint64_t state;
  };

  /// Prints the verdict; the return value is the test's exit code.
  inline int
  finish()
  {
    std::printf("%s: %d failure(s)\n", failures ? "FAILED" : "PASSED", failures);
    return failures ? 1 : 0;
  }
} // namespace test_checks
