// Distribution functions for the tests of an adjustment (Baarda's data
// snooping, the global test of σ0), in double precision.
//
// NormalQuantile: Φ⁻¹(p) (Acklam's rational approximation, then one Halley
//   step on erfc: |error| ~1e-15 over (1e-300, 1 − 1e-16)).
// ChiSquareCdf: P(χ²_f ≤ x) = P(f/2, x/2), the regularized lower incomplete
//   gamma function (series below a + 1, Lentz's continued fraction above;
//   Numerical Recipes 6.2), accuracy ~1e-14 for small f; the rounding of
//   lgamma(f/2) limits it to ~1e-9 at f = 1e6.
// ChiSquareQuantile: x with ChiSquareCdf(x, f) = p, by Newton steps from
//   the Wilson–Hilferty start, safeguarded by bisection.
// NoncentralityForPower: Baarda's δ0 = Φ⁻¹(1 − α0/2) + Φ⁻¹(β0), the
//   lower bound of the non-centrality a one-dimensional blunder must reach to
//   be found with power β0 by a two-sided test at level α0 (α0 = 0.1 %,
//   β0 = 80 %: δ0 = 4.13).

#ifndef UNIAT_ADJUST_STATISTICS_H_
#define UNIAT_ADJUST_STATISTICS_H_

namespace uniat::adjust {

double NormalQuantile(double p);                   // p in (0, 1)
double ChiSquareCdf(double x, double dof);         // x >= 0, dof > 0
double ChiSquareQuantile(double p, double dof);    // p in (0, 1), dof > 0
double NoncentralityForPower(double alpha0, double beta0);

}  // namespace uniat::adjust

#endif  // UNIAT_ADJUST_STATISTICS_H_
