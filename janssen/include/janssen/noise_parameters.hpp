#pragma once
// Gamma white noise G(x) with mean kappa and intensity I (paper eq 4-6).
//   lambda = kappa / I (gamma rate), a = lambda kappa = kappa^2 / I (shape per unit depth),
//   Gamma(x) - Gamma(u) ~ Gamma(shape a (x - u), rate lambda),
//   Laplace exponent Phi(q) = a log(1 + q / lambda); lambda = inf gives Phi(q) = kappa q (deterministic).
// All rates below are formed with log1p of the small quantity (see docs/theory.md).

namespace janssen {

class NoiseParameters {
 public:
  // kappa finite > 0; lambda > 0 or +inf (the deterministic limit). Throws std::invalid_argument.
  static NoiseParameters from_kappa_lambda(double kappa, double lambda);
  // kappa finite > 0; intensity finite >= 0 (0 = deterministic). Throws std::invalid_argument.
  static NoiseParameters from_kappa_intensity(double kappa, double intensity);
  // The paper's four parameters: kappa = kappa_K mu_m, I = I_K mu_I^2 (section 4).
  // All finite > 0 except I_K and mu_I, which may be 0 (deterministic).
  static NoiseParameters from_paper(double kappa_K, double I_K, double mu_m, double mu_I);

  double kappa() const { return kappa_; }
  double intensity() const { return intensity_; }
  double lambda() const { return lambda_; }
  // a = kappa lambda = kappa^2 / I, +inf when deterministic.
  double shape_rate() const { return shape_rate_; }
  bool deterministic() const { return deterministic_; }

  // Phi(q) = a log1p(q / lambda) (kappa q when deterministic); q >= 0.
  double laplace_exponent(double q) const;
  double P1() const { return p1_; }    // Phi(1)
  double P2() const { return p2_; }    // Phi(2)
  double P21() const { return p21_; }  // Phi(2) - Phi(1) = a log1p(1 / (lambda + 1))
  double D() const { return d_; }      // 2 Phi(1) - Phi(2) = a log1p(1 / (lambda (lambda + 2))) >= 0
  // Low-order parts: P1() + P1_lo() etc. equal the rates to about 1e-19 relative (the rates are
  // evaluated in long double; on x86-64 a 64-bit mantissa). Used where an error of half an ulp in a
  // rate is amplified, e.g. exp(-P1 dx) with P1 dx up to 500.
  double P1_lo() const { return p1_lo_; }
  double P2_lo() const { return p2_lo_; }

 private:
  NoiseParameters(double kappa, double intensity, double lambda);
  double kappa_, intensity_, lambda_, shape_rate_;
  bool deterministic_;
  double p1_, p2_, p21_, d_;
  double p1_lo_ = 0, p2_lo_ = 0;
};

}  // namespace janssen
