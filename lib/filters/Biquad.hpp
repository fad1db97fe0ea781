#pragma once
// Second-order digital filters for the control path, as PX4's sensor pipeline uses them:
// LowPassFilter2p (Butterworth low-pass, bilinear transform with prewarping; the gyro, D-term
// and velocity-derivative filters) and NotchFilter (a band-stop at a rotor frequency). Both are
// biquads on any value type with +, -, * double (double, Eigen vectors), allocation-free.
//
// A filter whose cutoff is 0, non-finite or at/above Nyquist passes its input through unchanged
// (PX4's convention for "disabled"). A non-finite output resets the filter to the input, so one
// bad sample cannot poison it forever.

#include <cmath>
#include <numbers>

namespace omnindt::filters {

namespace detail {
template <class T>
bool finite(const T &v) {
  if constexpr (std::is_arithmetic_v<T>) {
    return std::isfinite(v);
  } else {
    return v.allFinite();
  }
}
template <class T>
T zeroLike(const T &v) {
  return v * 0.0;
}
}  // namespace detail

struct BiquadCoefficients {
  double b0{1.0}, b1{0.0}, b2{0.0}, a1{0.0}, a2{0.0};  // y = b0 x + b1 x1 + b2 x2 - a1 y1 - a2 y2
  bool active{false};
  double dcGain() const { return (b0 + b1 + b2) / (1.0 + a1 + a2); }
};

/// Butterworth 2nd-order low-pass at cutoff_hz for samples at sample_hz.
inline BiquadCoefficients lowPassCoefficients(double sample_hz, double cutoff_hz) {
  BiquadCoefficients c;
  if (!(sample_hz > 0.0) || !(cutoff_hz > 0.0) || !std::isfinite(sample_hz) || !std::isfinite(cutoff_hz) ||
      cutoff_hz >= 0.5 * sample_hz) {
    return c;  // pass-through
  }
  const double ohm = std::tan(std::numbers::pi * cutoff_hz / sample_hz);
  const double k = 2.0 * std::cos(std::numbers::pi / 4.0) * ohm;  // sqrt(2) ohm: Butterworth
  const double norm = 1.0 + k + ohm * ohm;
  c.b0 = ohm * ohm / norm;
  c.b1 = 2.0 * c.b0;
  c.b2 = c.b0;
  c.a1 = 2.0 * (ohm * ohm - 1.0) / norm;
  c.a2 = (1.0 - k + ohm * ohm) / norm;
  c.active = true;
  return c;
}

/// Notch (band-stop) at notch_hz with -3 dB bandwidth bandwidth_hz.
inline BiquadCoefficients notchCoefficients(double sample_hz, double notch_hz, double bandwidth_hz) {
  BiquadCoefficients c;
  if (!(sample_hz > 0.0) || !(notch_hz > 0.0) || !(bandwidth_hz > 0.0) || !std::isfinite(sample_hz) ||
      !std::isfinite(notch_hz) || !std::isfinite(bandwidth_hz) || notch_hz >= 0.5 * sample_hz) {
    return c;
  }
  const double alpha = std::tan(std::numbers::pi * bandwidth_hz / sample_hz);
  const double beta = -std::cos(2.0 * std::numbers::pi * notch_hz / sample_hz);
  const double inv = 1.0 / (alpha + 1.0);
  c.b0 = inv;
  c.b1 = 2.0 * beta * inv;
  c.b2 = inv;
  c.a1 = c.b1;
  c.a2 = (1.0 - alpha) * inv;
  c.active = true;
  return c;
}

/// A biquad in direct form I (robust to coefficient changes while running).
template <class T>
class Biquad {
 public:
  void setCoefficients(const BiquadCoefficients &c) { c_ = c; }
  const BiquadCoefficients &coefficients() const { return c_; }
  bool active() const { return c_.active; }

  /// Starts from a steady state at `value` (no transient for a constant input).
  void reset(const T &value) {
    x1_ = x2_ = value;
    y1_ = y2_ = value * c_.dcGain();
    initialised_ = true;
  }

  T apply(const T &x) {
    if (!c_.active) return x;
    if (!initialised_) reset(x);
    T y = c_.b0 * x + c_.b1 * x1_ + c_.b2 * x2_ - c_.a1 * y1_ - c_.a2 * y2_;
    if (!detail::finite(y)) {
      if (!detail::finite(x)) return x;  // pass the bad sample on, keep the state
      reset(x);
      y = x * c_.dcGain();
    }
    x2_ = x1_;
    x1_ = x;
    y2_ = y1_;
    y1_ = y;
    return y;
  }

 private:
  BiquadCoefficients c_{};
  T x1_{}, x2_{}, y1_{}, y2_{};
  bool initialised_{false};
};

template <class T>
class LowPassFilter2p : public Biquad<T> {
 public:
  void setCutoff(double sample_hz, double cutoff_hz) { this->setCoefficients(lowPassCoefficients(sample_hz, cutoff_hz)); }
};

template <class T>
class NotchFilter : public Biquad<T> {
 public:
  void setNotch(double sample_hz, double notch_hz, double bandwidth_hz) {
    this->setCoefficients(notchCoefficients(sample_hz, notch_hz, bandwidth_hz));
  }
};

}  // namespace omnindt::filters
