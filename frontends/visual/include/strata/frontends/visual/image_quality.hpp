// Signal and noise of a grey image, measured on the image itself.
#pragma once

#include <opencv2/core.hpp>

namespace strata::visual {

/// Signal and noise of a raw grey image inside a mask, sampled every `stride` pixels. Noise:
/// Immerkær's Laplacian-difference operator N = [1 −2 1; −2 4 −2; 1 −2 1] has variance 36σ² on
/// white noise and cancels smooth signal (J. Immerkær, "Fast noise variance estimation", CVIU
/// 1996); the median of |I∗N| (not its mean) keeps texture edges out: σ = median|I∗N| / (0.6745·6).
/// Signal: √(var(I) − σ²). SNR = signal / noise (∞ for a noise-free image).
struct ImageQuality {
  double noise_dn = 0.0, signal_dn = 0.0, snr = 0.0, mean_dn = 0.0;
};
ImageQuality measureImageQuality(const cv::Mat& grey, const cv::Mat& mask, int stride = 4);

/// How far a corner stands above the noise: √(λ_min / λ_noise), with λ_min the smaller eigenvalue
/// of the structure tensor Σ ∇I ∇Iᵀ (central differences) over the square patch of side `side` at
/// (u, v), and λ_noise = n σ² / 2 what white noise of σ = noise_dn alone gives over its n pixels
/// (each central difference has variance σ²/2). An edge scores like noise along its direction,
/// so only corners, which constrain both image directions, score high. ∞ for noise_dn = 0.
double cornerSnr(const cv::Mat& grey, int u, int v, int side, double noise_dn);

}  // namespace strata::visual
