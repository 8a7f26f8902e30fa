// Gait metrics read off the midline the way a worm tracker reads a filmed
// worm. Only the midline geometry is used, never the simulator's internal
// state, so the same numbers can be compared with tracked real worms.
//
// Method in brief:
//  * curvature: turning angle over mean segment length at interior points;
//  * frequency: the curvature time series of a few points in the mid-body
//    band (30-70 % of the body) are detrended, a Hann-windowed periodogram
//    summed over those points picks the spectral peak on a grid, and the peak
//    is refined by maximising the power a least-squares sinusoid fit explains;
//    the tone must be large enough, last 1.5 periods and stand out of white
//    noise, or the body is reported as not undulating;
//  * wavelength/direction: at that frequency the least-squares sinusoid fit
//    gives every point's complex amplitude; its phase, unwrapped along the
//    body in the 20-80 % band, is fitted linearly against arc length, and a
//    travelling-wave index rejects standing waves.
#include "analysis/gait.hpp"

#include "analysis/record.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstddef>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

namespace lockworm::analysis {
namespace {

using Complex = std::complex<double>;

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// Body bands as fractions of body length from the head. The ends are left out
// because head searching and the tail's free end do not follow the body wave.
constexpr double kFrequencyBandLo = 0.3;
constexpr double kFrequencyBandHi = 0.7;
constexpr double kWaveBandLo = 0.2;
constexpr double kWaveBandHi = 0.8;
// Tolerance on the band edges so that a point sitting exactly on an edge is not
// lost to rounding in the arc-length sums.
constexpr double kBandEdgeSlack = 1e-9;

// Below this curvature amplitude (times body length) the body is taken to be
// still: it is far under any tracker's resolution and numerical noise on a
// straight body must not turn into a "frequency".
constexpr double kMinAmplitudeTimesLength = 1e-3;
// A peak with fewer periods than this in the record cannot be told apart from
// a slow drift of the posture.
constexpr double kMinPeriods = 1.5;
// The spectral peak must stand out of white noise (tracking jitter, irregular
// posture changes) with at most this false-alarm probability over the whole
// frequency search; see significant_fraction.
constexpr double kFalseAlarmProbability = 1e-3;
// Summing the periodogram over a handful of points already defeats the
// cancellation a single node of the wave would cause; more points only cost.
constexpr std::size_t kMaxSpectrumPoints = 5;
// Coarse grid spacing in units of 1/record length. The Hann main lobe is
// 4/T wide, so the grid peak is within 1/(4T) of the true one, and the
// refinement interval of +-1/(2T) around it stays inside the 2/T wide main
// lobe of the least-squares fit.
constexpr double kGridStepPerRecord = 0.5;
// Total fitted phase change over the wave band below which the wave is taken
// as a standing (in-phase) flexion rather than a travelling wave; it
// corresponds to a wavelength of tens of body lengths.
constexpr double kMinPhaseSpanRad = 0.1;
// Travelling-wave index (see measure_undulation) below which the body wave is
// too close to a standing wave for a direction and wavelength to mean much.
// The index of a mixture is (|F|^2 - |B|^2) / (|F|^2 + |B|^2); 0.3 is reached
// when the dominant wave's amplitude is 1.36 times the other's.
constexpr double kMinTravellingIndex = 0.3;
constexpr int kGoldenIterations = 60;
// Frequencies per block of the grid search; see periodogram_peak.
constexpr Eigen::Index kPhasorBlock = 64;

void validate(const std::vector<MidlineFrame>& frames, const Eigen::Vector2d& heading) {
  if (frames.size() < 2) {
    throw std::invalid_argument("measure_gait: need at least 2 frames, got " + std::to_string(frames.size()));
  }
  const std::size_t n = frames.front().points.size();
  if (n < 3) {
    throw std::invalid_argument("measure_gait: need at least 3 midline points per frame, got " + std::to_string(n));
  }
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const MidlineFrame& frame = frames[f];
    if (frame.points.size() != n) {
      throw std::invalid_argument("measure_gait: frame " + std::to_string(f) + " has " +
                                  std::to_string(frame.points.size()) + " midline points but frame 0 has " +
                                  std::to_string(n));
    }
    if (!std::isfinite(frame.time)) {
      throw std::invalid_argument("measure_gait: frame " + std::to_string(f) + " has a non-finite time");
    }
    if (f > 0 && !(frame.time > frames[f - 1].time)) {
      throw std::invalid_argument("measure_gait: frame times must increase strictly, but frame " + std::to_string(f) +
                                  " (t = " + std::to_string(frame.time) + ") does not follow frame " +
                                  std::to_string(f - 1) + " (t = " + std::to_string(frames[f - 1].time) + ")");
    }
    for (const Eigen::Vector2d& p : frame.points) {
      if (!std::isfinite(p.x()) || !std::isfinite(p.y())) {
        throw std::invalid_argument("measure_gait: frame " + std::to_string(f) + " has a non-finite midline point");
      }
    }
  }
  const double norm = heading.norm();
  if (!std::isfinite(norm) || !(norm > 0.0)) {
    throw std::invalid_argument("measure_gait: heading must be a finite, non-zero vector");
  }
}


// Sample times relative to the first frame with their quadrature weights and
// an orthonormal basis (under those weights) of constant and linear trends.
// Trapezoid weights keep the fits unbiased when frames are unevenly spaced.
class TimeBasis {
 public:
  explicit TimeBasis(const std::vector<MidlineFrame>& frames) {
    const auto n = static_cast<Eigen::Index>(frames.size());
    t_.resize(n);
    for (Eigen::Index j = 0; j < n; ++j) t_[j] = frames[static_cast<std::size_t>(j)].time - frames.front().time;
    duration_ = t_[n - 1];
    w_.resize(n);
    for (Eigen::Index j = 0; j < n; ++j) {
      const double left = j > 0 ? t_[j] - t_[j - 1] : 0.0;
      const double right = j + 1 < n ? t_[j + 1] - t_[j] : 0.0;
      w_[j] = 0.5 * (left + right);
    }
    e1_ = Eigen::VectorXd::Constant(n, 1.0 / std::sqrt(w_.sum()));
    // Centred, scaled time keeps the Gram-Schmidt step well conditioned.
    Eigen::VectorXd ramp = (t_.array() - 0.5 * duration_) / duration_;
    ramp -= dot(e1_, ramp) * e1_;
    e2_ = ramp / std::sqrt(dot(ramp, ramp));
  }

  [[nodiscard]] double dot(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const {
    return (a.array() * w_.array() * b.array()).sum();
  }
  void remove_trend(Eigen::Ref<Eigen::VectorXd> y) const {
    const double c1 = (e1_.array() * w_.array() * y.array()).sum();
    const double c2 = (e2_.array() * w_.array() * y.array()).sum();
    y -= c1 * e1_ + c2 * e2_;
  }
  [[nodiscard]] const Eigen::VectorXd& t() const { return t_; }
  [[nodiscard]] const Eigen::VectorXd& w() const { return w_; }
  [[nodiscard]] double duration() const { return duration_; }
  [[nodiscard]] double total_weight() const { return w_.sum(); }

 private:
  Eigen::VectorXd t_, w_, e1_, e2_;
  double duration_ = 0.0;
};

struct ToneFit {
  bool ok = false;
  double explained = 0.0;           // weighted power the sinusoid captures, summed over the series
  std::vector<Complex> amplitude;   // y(t) ~ Re(amplitude * exp(i 2 pi f t)) + trend
};

// Weighted least-squares fit of a sinusoid plus linear trend at one frequency
// to every column of y (columns already detrended). Maximising the explained
// power over frequency recovers a pure tone's frequency exactly, whatever the
// number of periods in the record, which a periodogram peak does not.
ToneFit fit_tone(const TimeBasis& tb, const Eigen::MatrixXd& y, double freq) {
  ToneFit fit;
  const Eigen::VectorXd phase = kTwoPi * freq * tb.t();
  Eigen::VectorXd c = phase.array().cos();
  Eigen::VectorXd s = phase.array().sin();
  // The trend is part of the model, so only the parts of cos/sin it cannot
  // explain carry the tone.
  tb.remove_trend(c);
  tb.remove_trend(s);
  const double g00 = tb.dot(c, c);
  const double g01 = tb.dot(c, s);
  const double g11 = tb.dot(s, s);
  const double det = g00 * g11 - g01 * g01;
  // Near zero frequency or at an alias of the sampling rate cos and sin are no
  // longer independent on these samples and the fit says nothing.
  if (!(det > 1e-12 * g00 * g11)) return fit;
  const Eigen::VectorXd wc = tb.w().cwiseProduct(c);
  const Eigen::VectorXd ws = tb.w().cwiseProduct(s);
  const Eigen::VectorXd r0 = y.transpose() * wc;
  const Eigen::VectorXd r1 = y.transpose() * ws;
  fit.amplitude.resize(static_cast<std::size_t>(y.cols()));
  for (Eigen::Index p = 0; p < y.cols(); ++p) {
    const double a = (g11 * r0[p] - g01 * r1[p]) / det;
    const double b = (g00 * r1[p] - g01 * r0[p]) / det;
    fit.explained += a * r0[p] + b * r1[p];
    fit.amplitude[static_cast<std::size_t>(p)] = Complex(a, -b);
  }
  fit.ok = true;
  return fit;
}

// Grid frequency of the largest Hann-windowed periodogram power summed over
// the columns of y. The window suppresses leakage from strong low-frequency
// content so the grid peak lands on the main lobe of the undulation.
double periodogram_peak(const TimeBasis& tb, const Eigen::MatrixXd& y, double f_lo, double f_hi, double df) {
  const Eigen::Index nf = y.rows();
  const Eigen::Index np = y.cols();
  const Eigen::ArrayXd hann = 0.5 * (1.0 - (kTwoPi / tb.duration() * tb.t().array()).cos());
  const Eigen::MatrixXd v = (tb.w().array() * hann).matrix().asDiagonal() * y;
  const auto n_grid = static_cast<Eigen::Index>(std::floor((f_hi - f_lo) / df)) + 1;
  // The grid is searched in blocks of kPhasorBlock frequencies. Splitting
  // exp(-i w t) into the block's base frequency times an offset that is the
  // same for every block lets one table of offsets serve all blocks, and turns
  // each block into a single real matrix product.
  const Eigen::Index nb = std::min(kPhasorBlock, n_grid);
  Eigen::MatrixXd offsets(nf, 2 * nb);  // [cos | sin] of -2 pi c df t
  for (Eigen::Index c = 0; c < nb; ++c) {
    const Eigen::ArrayXd angle = -kTwoPi * static_cast<double>(c) * df * tb.t().array();
    offsets.col(c) = angle.cos().matrix();
    offsets.col(nb + c) = angle.sin().matrix();
  }
  Eigen::MatrixXd based(nf, 2 * np);  // [re | im] of v exp(-i w_base t)
  double best_power = -1.0;
  double best_freq = f_lo;
  for (Eigen::Index k0 = 0; k0 < n_grid; k0 += nb) {
    const Eigen::ArrayXd angle = -kTwoPi * (f_lo + static_cast<double>(k0) * df) * tb.t().array();
    based.leftCols(np) = angle.cos().matrix().asDiagonal() * v;
    based.rightCols(np) = angle.sin().matrix().asDiagonal() * v;
    const Eigen::MatrixXd m = based.transpose() * offsets;
    const Eigen::MatrixXd re = m.topLeftCorner(np, nb) - m.bottomRightCorner(np, nb);
    const Eigen::MatrixXd im = m.topRightCorner(np, nb) + m.bottomLeftCorner(np, nb);
    const Eigen::RowVectorXd power = re.colwise().squaredNorm() + im.colwise().squaredNorm();
    const Eigen::Index n_valid = std::min(nb, n_grid - k0);
    Eigen::Index best_c = 0;
    const double block_best = power.head(n_valid).maxCoeff(&best_c);
    if (block_best > best_power) {
      best_power = block_best;
      best_freq = f_lo + static_cast<double>(k0 + best_c) * df;
    }
  }
  return best_freq;
}

// Golden-section maximisation of the explained power on [a, b]; the interval
// lies inside the main lobe found on the grid, where the power is unimodal.
double refine_peak(const TimeBasis& tb, const Eigen::MatrixXd& y, double a, double b) {
  const double inv_phi = (std::sqrt(5.0) - 1.0) / 2.0;
  auto power = [&](double f) {
    const ToneFit fit = fit_tone(tb, y, f);
    return fit.ok ? fit.explained : -1.0;
  };
  double x1 = b - inv_phi * (b - a);
  double x2 = a + inv_phi * (b - a);
  double p1 = power(x1);
  double p2 = power(x2);
  for (int it = 0; it < kGoldenIterations; ++it) {
    if (p1 < p2) {
      a = x1;
      x1 = x2;
      p1 = p2;
      x2 = a + inv_phi * (b - a);
      p2 = power(x2);
    } else {
      b = x2;
      x2 = x1;
      p2 = p1;
      x1 = b - inv_phi * (b - a);
      p1 = power(x1);
    }
  }
  return 0.5 * (a + b);
}

// Columns (interior point index - 1) of the interior points whose mean arc
// position lies in [lo, hi] of the body length.
std::vector<Eigen::Index> band_columns(const std::vector<double>& s_mean, double body_length, double lo, double hi) {
  std::vector<Eigen::Index> cols;
  for (std::size_t i = 1; i + 1 < s_mean.size(); ++i) {
    const double u = s_mean[i] / body_length;
    if (u >= lo - kBandEdgeSlack && u <= hi + kBandEdgeSlack) cols.push_back(static_cast<Eigen::Index>(i - 1));
  }
  return cols;
}

Eigen::MatrixXd detrended_columns(const TimeBasis& tb, const Eigen::MatrixXd& kappa,
                                  const std::vector<Eigen::Index>& cols) {
  Eigen::MatrixXd y(kappa.rows(), static_cast<Eigen::Index>(cols.size()));
  for (std::size_t c = 0; c < cols.size(); ++c) {
    const auto cc = static_cast<Eigen::Index>(c);
    y.col(cc) = kappa.col(cols[c]);
    tb.remove_trend(y.col(cc));
  }
  return y;
}

double median_step(const TimeBasis& tb) {
  std::vector<double> dt(static_cast<std::size_t>(tb.t().size() - 1));
  for (std::size_t j = 0; j < dt.size(); ++j) {
    const auto jj = static_cast<Eigen::Index>(j);
    dt[j] = tb.t()[jj + 1] - tb.t()[jj];
  }
  const auto mid = dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2);
  std::nth_element(dt.begin(), mid, dt.end());
  return *mid;
}

// Smallest fraction of the detrended variance a sinusoid fit must explain to
// be a real tone rather than the largest of the noise peaks. For one series of
// n white-noise samples the fraction two fitted parameters explain exceeds x
// with probability (1 - x)^((n - 4) / 2) (two more parameters are the trend);
// a union bound over the independent frequencies searched sets x. The band
// points' noise may be correlated, so they are not counted as independent
// series, which errs toward rejecting.
double significant_fraction(std::size_t n_frames, double independent_frequencies) {
  if (n_frames <= 5) return 1.0;
  const double exponent = 2.0 / (static_cast<double>(n_frames) - 4.0);
  return 1.0 - std::pow(kFalseAlarmProbability / std::max(1.0, independent_frequencies), exponent);
}

// Fills frequency, wavelength and direction; leaves them 0 when the body does
// not undulate measurably.
void measure_undulation(const std::vector<MidlineFrame>& frames, const Eigen::MatrixXd& kappa,
                        const std::vector<double>& s_mean, double body_length, GaitMetrics& out) {
  const TimeBasis tb(frames);
  const double duration = tb.duration();
  const double min_amplitude = kMinAmplitudeTimesLength / body_length;

  std::vector<Eigen::Index> freq_cols =
      band_columns(s_mean, body_length, kFrequencyBandLo, kFrequencyBandHi);
  if (freq_cols.empty()) {
    // Very uneven sampling can leave the band empty; the point nearest the
    // middle is the best stand-in.
    Eigen::Index best = 0;
    for (std::size_t i = 1; i + 1 < s_mean.size(); ++i) {
      const auto col = static_cast<Eigen::Index>(i - 1);
      const auto best_i = static_cast<std::size_t>(best + 1);
      if (std::abs(s_mean[i] / body_length - 0.5) < std::abs(s_mean[best_i] / body_length - 0.5)) best = col;
    }
    freq_cols.push_back(best);
  }
  if (freq_cols.size() > kMaxSpectrumPoints) {
    std::vector<Eigen::Index> picked;
    for (std::size_t q = 0; q < kMaxSpectrumPoints; ++q) {
      picked.push_back(freq_cols[q * (freq_cols.size() - 1) / (kMaxSpectrumPoints - 1)]);
    }
    freq_cols = picked;
  }
  const Eigen::MatrixXd y = detrended_columns(tb, kappa, freq_cols);

  // Cheap early exit for a still body: a sinusoid's amplitude is sqrt(2) times
  // its RMS, so (up to end effects) no column can hold a tone above the
  // threshold.
  double max_amplitude = 0.0;
  for (Eigen::Index p = 0; p < y.cols(); ++p) {
    const Eigen::VectorXd col = y.col(p);
    max_amplitude = std::max(max_amplitude, std::sqrt(2.0 * tb.dot(col, col) / tb.total_weight()));
  }
  if (max_amplitude < min_amplitude) return;

  const double f_min = kMinPeriods / duration;
  const double f_nyquist = 0.5 / median_step(tb);
  if (f_nyquist < f_min) return;
  // The grid starts below f_min so that a slow drift shows up as a peak below
  // f_min (and is rejected) instead of leaking onto the first grid point.
  const double f_lo = 0.5 / duration;
  const double df = kGridStepPerRecord / duration;
  const double f_grid = periodogram_peak(tb, y, f_lo, f_nyquist, df);
  const double freq = refine_peak(tb, y, std::max(f_lo, f_grid - df), std::min(f_nyquist, f_grid + df));
  if (freq < f_min) return;

  const ToneFit mid_fit = fit_tone(tb, y, freq);
  if (!mid_fit.ok) return;
  double variance = 0.0;
  for (Eigen::Index p = 0; p < y.cols(); ++p) {
    const Eigen::VectorXd col = y.col(p);
    variance += tb.dot(col, col);
  }
  const double independent_frequencies = (f_nyquist - f_lo) * duration;
  if (mid_fit.explained < significant_fraction(frames.size(), independent_frequencies) * variance) return;
  double mean_amplitude = 0.0;
  for (const Complex& a : mid_fit.amplitude) mean_amplitude += std::abs(a);
  mean_amplitude /= static_cast<double>(mid_fit.amplitude.size());
  if (mean_amplitude < min_amplitude) return;
  out.frequency_hz = freq;

  const std::vector<Eigen::Index> wave_cols = band_columns(s_mean, body_length, kWaveBandLo, kWaveBandHi);
  if (wave_cols.size() < 2) return;
  const ToneFit wave_fit = fit_tone(tb, detrended_columns(tb, kappa, wave_cols), freq);
  if (!wave_fit.ok) return;

  // Unwrap along the body: neighbouring points are assumed to differ by less
  // than half a cycle, i.e. at least two samples per wavelength.
  const std::size_t n = wave_cols.size();
  std::vector<double> phase(n);
  std::vector<double> s(n);
  for (std::size_t q = 0; q < n; ++q) {
    s[q] = s_mean[static_cast<std::size_t>(wave_cols[q]) + 1];
    const double raw = std::arg(wave_fit.amplitude[q]);
    phase[q] = q == 0 ? raw : phase[q - 1] + std::remainder(raw - std::arg(wave_fit.amplitude[q - 1]), kTwoPi);
  }
  // Weighting by squared amplitude keeps points near a node of the wave,
  // whose phase is mostly noise, from steering the fit.
  double sw = 0.0, ss = 0.0, sp = 0.0;
  for (std::size_t q = 0; q < n; ++q) {
    const double wq = std::norm(wave_fit.amplitude[q]);
    sw += wq;
    ss += wq * s[q];
    sp += wq * phase[q];
  }
  if (!(sw > 0.0)) return;
  const double s_bar = ss / sw;
  const double p_bar = sp / sw;
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t q = 0; q < n; ++q) {
    const double wq = std::norm(wave_fit.amplitude[q]);
    sxx += wq * (s[q] - s_bar) * (s[q] - s_bar);
    sxy += wq * (s[q] - s_bar) * (phase[q] - p_bar);
  }
  if (!(sxx > 0.0)) return;
  const double k = sxy / sxx;  // rad per metre of arc length
  if (std::abs(k) * (s.back() - s.front()) < kMinPhaseSpanRad) return;
  // The fit alone cannot tell a travelling wave from a standing one (a flat
  // phase with jumps of pi at the nodes) or from a mixture. The amplitude-
  // weighted mean phase gradient can: for a sum of a head->tail wave F and a
  // tail->head wave B it is, in the continuum limit, proportional to
  // |F|^2 - |B|^2 (the cross terms cancel exactly), so relative to the
  // fitted slope it is 1 for a pure travelling wave, 0 for a standing one and
  // negative when the fit's sign is not the dominant direction.
  double flux = 0.0;
  double flux_scale = 0.0;
  for (std::size_t q = 0; q + 1 < n; ++q) {
    const Complex a = wave_fit.amplitude[q];
    const Complex b = wave_fit.amplitude[q + 1];
    const double w = std::abs(a) * std::abs(b);
    flux += w * std::arg(std::conj(a) * b);
    flux_scale += w * k * (s[q + 1] - s[q]);
  }
  if (flux_scale == 0.0 || !(flux / flux_scale >= kMinTravellingIndex)) return;
  out.wavelength_body_lengths = kTwoPi / std::abs(k) / body_length;
  // The phase is a lead: a posterior point that lags has a smaller phase, so a
  // phase falling toward the tail is a wave running head->tail.
  out.wave_direction = k < 0.0 ? 1.0 : -1.0;
}

}  // namespace

// Arc-length weighted centroid, i.e. the centre of mass of a uniform wire
// along the midline. Unlike the plain mean of the points it hardly moves when
// a tracker spaces its samples unevenly along the body.
Eigen::Vector2d wire_centroid(const std::vector<Eigen::Vector2d>& pts) {
  Eigen::Vector2d moment = Eigen::Vector2d::Zero();
  double length = 0.0;
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const double seg = (pts[i + 1] - pts[i]).norm();
    moment += seg * 0.5 * (pts[i] + pts[i + 1]);
    length += seg;
  }
  return moment / length;
}

std::vector<double> midline_curvature(const std::vector<Eigen::Vector2d>& points) {
  if (points.size() < 3) return {};
  std::vector<double> kappa(points.size() - 2);
  for (std::size_t i = 1; i + 1 < points.size(); ++i) {
    // Scalar arithmetic: this runs for every point of every frame, and
    // fixed-size Eigen expressions are slow in unoptimised sanitizer builds.
    const double ax = points[i].x() - points[i - 1].x();
    const double ay = points[i].y() - points[i - 1].y();
    const double bx = points[i + 1].x() - points[i].x();
    const double by = points[i + 1].y() - points[i].y();
    // atan2 of cross and dot gives the signed turning angle without the loss
    // of precision acos suffers for nearly straight midlines.
    const double turn = std::atan2(ax * by - ay * bx, ax * bx + ay * by);
    const double mean_length = 0.5 * (std::hypot(ax, ay) + std::hypot(bx, by));
    kappa[i - 1] = mean_length > 0.0 ? turn / mean_length : 0.0;
  }
  return kappa;
}

std::vector<double> side_curvature(const physics::Model& model, const physics::VecX& x,
                                   physics::LyingSide lying_on, double body_length) {
  const std::vector<physics::Vec3> centres = physics::ring_centres(model, x);
  const std::size_t rings = centres.size();
  if (rings < 3) return {};
  std::vector<Eigen::Vector2d> points;
  points.reserve(rings);
  for (const physics::Vec3& c : centres) points.emplace_back(c.x(), c.y());
  const std::vector<double> kappa = midline_curvature(points);
  const physics::Geometry& g = model.geometry();
  const int surface = g.surface_nodes_per_ring;
  // Surface node k sits at angle (k + 1/2) 2 pi / n from the dorsal axis
  // towards the left, so the offsets projected on cos (sin) of that angle
  // point dorsal (left).
  const bool dorsal = lying_on != physics::LyingSide::ventral;
  std::vector<double> row(rings, 0.0);
  for (std::size_t r = 1; r + 1 < rings; ++r) {
    Eigen::Vector2d side = Eigen::Vector2d::Zero();
    for (int k = 0; k < surface; ++k) {
      const int node = g.rings[r][static_cast<std::size_t>(k)];
      const double phi = (k + 0.5) * kTwoPi / surface;
      const Eigen::Vector2d offset(x[3 * node] - centres[r].x(), x[3 * node + 1] - centres[r].y());
      side += offset * (dorsal ? std::cos(phi) : std::sin(phi));
    }
    // midline_curvature is positive turning left of the head-to-tail
    // direction; the sign says whether that left is the facing side.
    const Eigen::Vector2d tangent = (points[r] - points[r - 1]).normalized() + (points[r + 1] - points[r]).normalized();
    const double facing = -tangent.y() * side.x() + tangent.x() * side.y();
    row[r] = (facing >= 0.0 ? 1.0 : -1.0) * kappa[r - 1] * body_length;
  }
  row.front() = row[1];
  row.back() = row[rings - 2];
  return row;
}

MidlineFrame midline(const physics::Model& model, const physics::State& s) {
  MidlineFrame f;
  f.time = s.time;
  for (const physics::Vec3& c : physics::ring_centres(model, s.x)) f.points.emplace_back(c.x(), c.y());
  return f;
}

GaitMetrics measure_gait(const std::vector<MidlineFrame>& frames, const Eigen::Vector2d& heading) {
  validate(frames, heading);
  const Eigen::Vector2d dir = heading.normalized();
  const std::size_t n_frames = frames.size();
  const std::size_t n_points = frames.front().points.size();

  Eigen::MatrixXd kappa(static_cast<Eigen::Index>(n_frames), static_cast<Eigen::Index>(n_points - 2));
  std::vector<double> s_mean(n_points, 0.0);
  for (std::size_t f = 0; f < n_frames; ++f) {
    const std::vector<Eigen::Vector2d>& pts = frames[f].points;
    double s = 0.0;
    for (std::size_t i = 1; i < n_points; ++i) {
      s += (pts[i] - pts[i - 1]).norm();
      s_mean[i] += s;
    }
    if (!(s > 0.0)) {
      throw std::invalid_argument("measure_gait: frame " + std::to_string(f) + " has a midline of zero length");
    }
    const std::vector<double> k = midline_curvature(pts);
    for (std::size_t i = 0; i < k.size(); ++i) {
      kappa(static_cast<Eigen::Index>(f), static_cast<Eigen::Index>(i)) = k[i];
    }
  }
  for (double& s : s_mean) s /= static_cast<double>(n_frames);
  const double body_length = s_mean.back();

  GaitMetrics out;
  out.distance_m = (wire_centroid(frames.back().points) - wire_centroid(frames.front().points)).dot(dir);
  out.speed_m_per_s = out.distance_m / (frames.back().time - frames.front().time);
  measure_undulation(frames, kappa, s_mean, body_length, out);
  return out;
}

GaitMetrics measure_gait_in_windows(const MidlineRecord& record, const Eigen::Vector2d& heading, double window_s) {
  if (!(window_s > 0.0) || !std::isfinite(window_s)) {
    throw std::invalid_argument("measure_gait_in_windows: the window must be a positive number of seconds");
  }
  if (record.size() < 2) {
    throw std::invalid_argument("measure_gait: need at least 2 frames, got " + std::to_string(record.size()));
  }
  const double t0 = record.front().time;
  const double span = record.back().time - t0;
  const auto windows = static_cast<std::size_t>(std::max(1.0, std::ceil(span / window_s - 1e-9)));
  if (windows == 1 && record.size() <= kMaxGaitWindowFrames) {
    std::vector<MidlineFrame> frames;
    frames.reserve(record.size());
    record.walk([&](const MidlineFrame& f) {
      frames.push_back(f);
      return true;
    });
    return measure_gait(frames, heading);
  }
  const double length = span / static_cast<double>(windows);
  // Frames are taken at even steps, so each window holds about size/windows.
  const std::size_t stride =
      (record.size() + windows * kMaxGaitWindowFrames - 1) / (windows * kMaxGaitWindowFrames);

  double frequency_sum = 0.0, frequency_weight = 0.0;
  double wavelength_sum = 0.0, wavelength_weight = 0.0;
  double direction_sum = 0.0;
  std::vector<MidlineFrame> frames;
  const auto measure_window = [&] {
    if (frames.size() >= 2) {
      const GaitMetrics g = measure_gait(frames, heading);
      const double weight = frames.back().time - frames.front().time;
      if (g.frequency_hz > 0.0) {
        frequency_sum += weight * g.frequency_hz;
        frequency_weight += weight;
      }
      if (g.wavelength_body_lengths > 0.0) {
        wavelength_sum += weight * g.wavelength_body_lengths;
        wavelength_weight += weight;
        direction_sum += weight * g.wave_direction;
      }
    }
    frames.clear();
  };
  std::size_t window = 0, in_window = 0;
  record.walk([&](const MidlineFrame& f) {
    const double position = std::floor((f.time - t0) / length);
    const std::size_t w = position > 0.0 ? std::min(windows - 1, static_cast<std::size_t>(position)) : 0;
    if (w != window) {
      measure_window();
      window = w;
      in_window = 0;
    }
    if (in_window++ % stride == 0) frames.push_back(f);
    return true;
  });
  measure_window();

  validate({record.front(), record.back()}, heading);
  GaitMetrics out;
  out.distance_m =
      (wire_centroid(record.back().points) - wire_centroid(record.front().points)).dot(heading.normalized());
  out.speed_m_per_s = out.distance_m / span;
  if (frequency_weight > 0.0) out.frequency_hz = frequency_sum / frequency_weight;
  if (wavelength_weight > 0.0) {
    out.wavelength_body_lengths = wavelength_sum / wavelength_weight;
    out.wave_direction = direction_sum > 0.0 ? 1.0 : direction_sum < 0.0 ? -1.0 : 0.0;
  }
  return out;
}

}  // namespace lockworm::analysis
