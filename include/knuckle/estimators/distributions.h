// The sampling distributions the calibration's intervals and tests need (calibration.h): Student's t,
// chi-square and F, their distribution functions and quantiles. Written out (the regularised
// incomplete beta and gamma functions, as in Numerical Recipes §6.2 and §6.4) because the project
// takes no statistics library; tested against tabulated values.
#pragma once

namespace knuckle::stats {

// Regularised incomplete beta I_x(a, b), x in [0, 1], a, b > 0.
double incomplete_beta(double a, double b, double x);
// Regularised lower incomplete gamma P(a, x), a > 0, x ≥ 0.
double incomplete_gamma(double a, double x);

double student_t_cdf(double t, double dof);
double chi_square_cdf(double x, double dof);
double f_cdf(double x, double dof1, double dof2);

// Quantiles: the x with cdf(x) = p, p in (0, 1).
double student_t_quantile(double p, double dof);
double chi_square_quantile(double p, double dof);
double f_quantile(double p, double dof1, double dof2);

}  // namespace knuckle::stats
