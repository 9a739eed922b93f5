// Quintic and quartic polynomials in time from boundary conditions (Werling-style lattice primitives).
#pragma once

#include <array>

namespace lgl::planning {

/// p(t) = c[0] + c[1] t + ... + c[5] t^5; a quartic has c[5] = 0. Pure value type.
struct Polynomial {
  std::array<double, 6> c{};  ///< coefficients, lowest order first

  /// p(t).
  [[nodiscard]] double value(double t) const {
    return c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * (c[4] + t * c[5]))));
  }
  /// dp/dt.
  [[nodiscard]] double d1(double t) const {
    return c[1] + t * (2 * c[2] + t * (3 * c[3] + t * (4 * c[4] + t * 5 * c[5])));
  }
  /// d2p/dt2.
  [[nodiscard]] double d2(double t) const {
    return 2 * c[2] + t * (6 * c[3] + t * (12 * c[4] + t * 20 * c[5]));
  }
  /// d3p/dt3.
  [[nodiscard]] double d3(double t) const { return 6 * c[3] + t * (24 * c[4] + t * 60 * c[5]); }

  /// Integral of (d3p/dt3)^2 over [0, T] (squared-jerk cost), in closed form.
  [[nodiscard]] double squared_jerk_integral(double T) const {
    // j(t) = a + b t + e t^2 with a = 6c3, b = 24c4, e = 60c5.
    const double a = 6 * c[3], b = 24 * c[4], e = 60 * c[5];
    const double T2 = T * T, T3 = T2 * T;
    return a * a * T + a * b * T2 + (b * b + 2 * a * e) * T3 / 3 + b * e * T2 * T2 / 2 +
           e * e * T3 * T2 / 5;
  }
};

/// The quintic with p(0) = x0, p'(0) = v0, p''(0) = a0, p(T) = x1, p'(T) = v1, p''(T) = a1.
/// Requires T > 0 (not checked: hot path; callers sample T from a validated grid).
[[nodiscard]] inline Polynomial quintic(double x0, double v0, double a0, double x1, double v1,
                                        double a1, double T) {
  // Residuals the cubic-and-up part must supply at T, solved in closed form
  // (scaled unknowns A = c3 T^3, B = c4 T^4, C = c5 T^5).
  const double h = x1 - x0 - v0 * T - 0.5 * a0 * T * T;
  const double dv = (v1 - v0 - a0 * T) * T;
  const double da = (a1 - a0) * T * T;
  const double A = 10 * h - 4 * dv + 0.5 * da;
  const double B = -15 * h + 7 * dv - da;
  const double C = 6 * h - 3 * dv + 0.5 * da;
  const double T3 = T * T * T;
  return Polynomial{{x0, v0, 0.5 * a0, A / T3, B / (T3 * T), C / (T3 * T * T)}};
}

/// The quartic with p(0) = x0, p'(0) = v0, p''(0) = a0, p'(T) = v1, p''(T) = a1 (end position free:
/// velocity keeping). Requires T > 0.
[[nodiscard]] inline Polynomial quartic(double x0, double v0, double a0, double v1, double a1,
                                        double T) {
  // Scaled unknowns A = c3 T^3, B = c4 T^4: 3A + 4B = dv, 6A + 12B = da.
  const double dv = (v1 - v0 - a0 * T) * T;
  const double da = (a1 - a0) * T * T;
  const double B = (da - 2 * dv) / 4;
  const double A = (dv - 4 * B) / 3;
  const double T3 = T * T * T;
  return Polynomial{{x0, v0, 0.5 * a0, A / T3, B / (T3 * T), 0.0}};
}

}  // namespace lgl::planning
