// The wind as a velocity field (sim/wind.h): the 1-cosine gust against its formula, the Dryden
// turbulence's variance and power spectrum against MIL-F-8785C's (estimated from long seeded
// samples, tolerances from the estimators' own spread), determinism from the seed.

#include "uamp/sim/wind.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <vector>

namespace uamp::sim {
namespace {

// In-place radix-2 FFT (size a power of two).
void Fft(std::vector<std::complex<double>>* data) {
  std::vector<std::complex<double>>& a = *data;
  const std::size_t n = a.size();
  for (std::size_t i = 1, j = 0; i < n; ++i) {
    std::size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(a[i], a[j]);
  }
  for (std::size_t len = 2; len <= n; len <<= 1) {
    const std::complex<double> w_len = std::polar(1.0, -2.0 * M_PI / static_cast<double>(len));
    for (std::size_t i = 0; i < n; i += len) {
      std::complex<double> w = 1.0;
      for (std::size_t k = 0; k < len / 2; ++k) {
        const std::complex<double> u = a[i + k], v = a[i + k + len / 2] * w;
        a[i + k] = u + v;
        a[i + k + len / 2] = u - v;
        w *= w_len;
      }
    }
  }
}

// Mean and standard error of the mean of independent estimates.
struct Estimate {
  double mean = 0.0;
  double standard_error = 0.0;
};
Estimate MeanAndError(const std::vector<double>& values) {
  Estimate e;
  for (double v : values) e.mean += v;
  e.mean /= static_cast<double>(values.size());
  double ss = 0.0;
  for (double v : values) ss += (v - e.mean) * (v - e.mean);
  e.standard_error = std::sqrt(ss / (values.size() - 1.0) / values.size());
  return e;
}

TEST(WindGust, VelocityFollowsTheOneCosineFormulaOnTopOfTheMean) {
  planner::WindVelocity options;
  options.mean_W = Eigen::Vector3d(1.0, 0.5, 0.0);
  // start 0.3 s, duration 0.8 s, amplitude 4 m/s.
  const planner::WindGust gust{0.3, 0.8, 4.0, Eigen::Vector3d(0.0, 0.6, 0.8)};
  options.gust = gust;
  const double h = 0.001;
  WindField field(options, h);
  double peak = 0.0, peak_time = 0.0;
  for (int n = 0; n < 1500; ++n) {
    const double t = n * h;
    const double since = t - gust.start_s;
    const double expected = since < 0.0 || since > gust.duration_s
                                ? 0.0
                                : 2.0 * (1.0 - std::cos(2.0 * M_PI * since / gust.duration_s));
    const Eigen::Vector3d v = field.Velocity();
    const Eigen::Vector3d want = options.mean_W + expected * gust.direction_W;
    ASSERT_LT((v - want).norm(), 1e-9)
        << "t = " << t << " v = " << v.transpose() << " want = " << want.transpose();
    const double g = (v - options.mean_W).norm();
    if (g > peak) {
      peak = g;
      peak_time = t;
    }
    field.Advance();
    EXPECT_NEAR(field.time_s(), (n + 1) * h, 1e-12);
  }
  // The peak: A at t₀ + d/2; continuous at both ends (no jump).
  EXPECT_NEAR(peak, 4.0, 1e-9);
  EXPECT_NEAR(peak_time, 0.7, 1e-9);
  EXPECT_LT((WindField::GustVelocity(gust, 0.3 + 1e-6)).norm(), 1e-9);
  EXPECT_LT((WindField::GustVelocity(gust, 1.1 - 1e-6)).norm(), 1e-9);
}

TEST(WindGust, TurbulenceAxesFollowTheMeanWindsHorizontalDirection) {
  const Eigen::Matrix3d R = WindField::TurbulenceAxes(Eigen::Vector3d(0.0, 3.0, 1.0));
  EXPECT_LT((R.col(0) - Eigen::Vector3d::UnitY()).norm(), 1e-12);
  EXPECT_LT((R.col(2) - Eigen::Vector3d::UnitZ()).norm(), 1e-12);
  EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  EXPECT_LT(
      (WindField::TurbulenceAxes(Eigen::Vector3d::Zero()).col(0) - Eigen::Vector3d::UnitX()).norm(),
      1e-12);
  planner::WindVelocity still;
  EXPECT_EQ(WindField::TurbulenceAirspeed(still), 1.0);
  still.mean_W = Eigen::Vector3d(3.0, 4.0, 0.0);
  EXPECT_EQ(WindField::TurbulenceAirspeed(still), 5.0);
}

planner::WindTurbulence Turbulence(std::uint32_t seed) {
  planner::WindTurbulence t;
  t.sigma_m_s = Eigen::Vector3d(1.0, 0.8, 0.5);
  t.length_scale_m = Eigen::Vector3d(4.0, 4.0, 2.0);
  t.seed = seed;
  return t;
}

// The one-sided PSD of the process sampled at h (the continuous model's images folded in).
double SampledPsd(int axis, double sigma, double length, double airspeed, double omega, double h) {
  const double omega_s = 2.0 * M_PI / h;
  double sum = 0.0;
  for (int k = -200; k <= 200; ++k) {
    sum += DrydenTurbulence::Psd(axis, sigma, length, airspeed, std::abs(omega + k * omega_s));
  }
  return sum;
}

TEST(DrydenTurbulence, ModelSpectraIntegrateToTheVariance) {
  for (int axis = 0; axis < 3; ++axis) {
    // ∫₀^∞ Φ dω by the substitution ω = tan θ (midpoint rule on θ).
    const int n = 200000;
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
      const double theta = (i + 0.5) / n * M_PI / 2.0;
      const double omega = std::tan(theta);
      sum += DrydenTurbulence::Psd(axis, 0.7, 3.0, 2.0, omega) * (1.0 + omega * omega) *
             (M_PI / 2.0 / n);
    }
    EXPECT_NEAR(sum, 0.49, 1e-6) << "axis " << axis;
  }
}

TEST(DrydenTurbulence, VarianceAndPowerSpectrumMatchTheModelInFrequencyBands) {
  const double h = 0.05, airspeed = 2.0;
  const planner::WindTurbulence options = Turbulence(7);
  DrydenTurbulence turbulence(options, airspeed, h);
  constexpr int kSegment = 2048;  // 102.4 s = 25–50 filter time constants
  constexpr int kSegments = 128;
  // Hann window; one-sided PSD estimate per rad/s: Φ̂(ω_k) = h |Σ w_n x_n e^{−iω_k n h}|² / (π Σ
  // w²).
  std::vector<double> window(kSegment);
  double window_power = 0.0;
  for (int n = 0; n < kSegment; ++n) {
    window[n] = 0.5 * (1.0 - std::cos(2.0 * M_PI * n / kSegment));
    window_power += window[n] * window[n];
  }
  const std::vector<int> band_edges = {3, 6, 12, 24, 48, 96, 192, 384, 768};  // bins
  const int bands = static_cast<int>(band_edges.size()) - 1;
  // [axis][band] → per-segment band means; [axis] → per-segment mean squares.
  std::vector<std::vector<std::vector<double>>> band_values(
      3, std::vector<std::vector<double>>(bands));
  std::vector<std::vector<double>> mean_squares(3);
  std::vector<std::vector<double>> samples(3, std::vector<double>(kSegment));
  for (int s = 0; s < kSegments; ++s) {
    for (int n = 0; n < kSegment; ++n) {
      const Eigen::Vector3d v = turbulence.Velocity();
      for (int a = 0; a < 3; ++a) samples[a][n] = v[a];
      turbulence.Advance();
    }
    for (int a = 0; a < 3; ++a) {
      double ms = 0.0;
      std::vector<std::complex<double>> x(kSegment);
      for (int n = 0; n < kSegment; ++n) {
        ms += samples[a][n] * samples[a][n];
        x[n] = window[n] * samples[a][n];
      }
      mean_squares[a].push_back(ms / kSegment);
      Fft(&x);
      for (int b = 0; b < bands; ++b) {
        double sum = 0.0;
        for (int k = band_edges[b]; k < band_edges[b + 1]; ++k) {
          sum += h * std::norm(x[k]) / (M_PI * window_power);
        }
        band_values[a][b].push_back(sum / (band_edges[b + 1] - band_edges[b]));
      }
    }
  }
  const double d_omega = 2.0 * M_PI / (kSegment * h);
  for (int a = 0; a < 3; ++a) {
    const double sigma = options.sigma_m_s[a], length = options.length_scale_m[a];
    // Variance: the batch means' spread gives the tolerance (4 standard errors).
    const Estimate var = MeanAndError(mean_squares[a]);
    EXPECT_LT(std::abs(var.mean - sigma * sigma), 4.0 * var.standard_error)
        << "axis " << a << ": variance " << var.mean << " vs σ² " << sigma * sigma
        << ", standard error " << var.standard_error;
    for (int b = 0; b < bands; ++b) {
      double model = 0.0;
      for (int k = band_edges[b]; k < band_edges[b + 1]; ++k) {
        model += SampledPsd(a, sigma, length, airspeed, k * d_omega, h);
      }
      model /= band_edges[b + 1] - band_edges[b];
      const Estimate psd = MeanAndError(band_values[a][b]);
      EXPECT_LT(std::abs(psd.mean - model), 4.0 * psd.standard_error)
          << "axis " << a << " band [" << band_edges[b] * d_omega << ", "
          << band_edges[b + 1] * d_omega << ") rad/s: estimate " << psd.mean << " vs model "
          << model << ", difference " << psd.mean - model << ", standard error "
          << psd.standard_error;
      // The estimator resolves the model: the tolerance is a small part of the value.
      EXPECT_LT(4.0 * psd.standard_error, 0.4 * model) << "axis " << a << " band " << b;
    }
  }
}

TEST(DrydenTurbulence, StationaryVarianceAtThePhysicsStep) {
  // At the simulator's 1 ms step the exact discretisation keeps the variance (no drift from h).
  const double h = 0.001, airspeed = 5.0;
  planner::WindTurbulence options = Turbulence(3);
  options.length_scale_m = Eigen::Vector3d(5.0, 5.0, 2.5);  // T = 1, 1, 0.5 s
  DrydenTurbulence turbulence(options, airspeed, h);
  constexpr int kBatch = 20000;  // 20 s, 20–40 time constants
  constexpr int kBatches = 100;
  std::vector<std::vector<double>> batches(3);
  for (int b = 0; b < kBatches; ++b) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int n = 0; n < kBatch; ++n) {
      sum += turbulence.Velocity().cwiseAbs2();
      turbulence.Advance();
    }
    for (int a = 0; a < 3; ++a) batches[a].push_back(sum[a] / kBatch);
  }
  for (int a = 0; a < 3; ++a) {
    const double s2 = options.sigma_m_s[a] * options.sigma_m_s[a];
    const Estimate var = MeanAndError(batches[a]);
    EXPECT_LT(std::abs(var.mean - s2), 4.0 * var.standard_error)
        << "axis " << a << ": " << var.mean << " vs " << s2 << " ± " << var.standard_error;
  }
}

TEST(DrydenTurbulence, SameSeedSameSequenceOtherSeedOther) {
  DrydenTurbulence a(Turbulence(11), 2.0, 0.001), b(Turbulence(11), 2.0, 0.001),
      c(Turbulence(12), 2.0, 0.001);
  bool differs = false;
  for (int n = 0; n < 1000; ++n) {
    ASSERT_EQ(a.Velocity(), b.Velocity()) << "step " << n;
    differs = differs || a.Velocity() != c.Velocity();
    a.Advance();
    b.Advance();
    c.Advance();
  }
  EXPECT_TRUE(differs);
  // The sensors' seed is not the turbulence's: a field is a function of its own options only.
  planner::WindVelocity field_options;
  field_options.turbulence = Turbulence(11);
  WindField f(field_options, 0.001), g(field_options, 0.001);
  for (int n = 0; n < 100; ++n) {
    ASSERT_EQ(f.Velocity(), g.Velocity());
    f.Advance();
    g.Advance();
  }
}

TEST(DrydenTurbulence, ZeroIntensityIsStillAirAndBadValuesThrow) {
  planner::WindTurbulence options = Turbulence(1);
  options.sigma_m_s.setZero();
  DrydenTurbulence t(options, 2.0, 0.001);
  for (int n = 0; n < 100; ++n, t.Advance()) ASSERT_EQ(t.Velocity(), Eigen::Vector3d::Zero());
  options.length_scale_m[1] = 0.0;
  EXPECT_THROW(DrydenTurbulence(options, 2.0, 0.001), std::invalid_argument);
  EXPECT_THROW(DrydenTurbulence(Turbulence(1), 0.0, 0.001), std::invalid_argument);
  planner::WindVelocity field;
  field.gust = planner::WindGust{};
  field.gust->duration_s = 0.0;
  EXPECT_THROW(WindField(field, 0.001), std::invalid_argument);
}

TEST(AxialInflow, ThrustFallsWithInflowFromTheIntakeAndRisesFromBelowUpToTheCap) {
  EXPECT_DOUBLE_EQ(AxialInflowThrustFactor(5.0, 0.0, 1.5), 1.0);
  EXPECT_DOUBLE_EQ(AxialInflowThrustFactor(5.0, 2.0, 1.5), 0.8);
  EXPECT_DOUBLE_EQ(AxialInflowThrustFactor(5.0, -2.0, 1.5), 1.2);
  EXPECT_DOUBLE_EQ(AxialInflowThrustFactor(5.0, 20.0, 1.5), 0.0);
  EXPECT_DOUBLE_EQ(AxialInflowThrustFactor(5.0, -20.0, 1.5), 1.5);
  EXPECT_DOUBLE_EQ(AxialInflowThrustFactor(0.0, 3.0, 1.5), 1.0);
}

}  // namespace
}  // namespace uamp::sim
