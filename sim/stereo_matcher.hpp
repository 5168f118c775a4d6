#pragma once

#include <cstdint>
#include <memory>
#include <vector>

namespace posetriage::sim {

/// An 8-bit grey image, row-major.
struct GrayImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;

  std::uint8_t at(int u, int v) const { return pixels[static_cast<std::size_t>(v) * width + u]; }
};

/// Semi-global matching of a rectified stereo pair, as an active-stereo depth camera does it:
/// 7x7 census transform, Hamming cost, box aggregation, SGM along four paths, winner takes all
/// with a uniqueness ratio, equiangular sub-pixel fit on the aggregated cost, left-right
/// consistency check and a 3x3 median filter.
struct StereoMatcherConfig {
  int max_disparity = 128;     ///< px, disparities 0 .. max_disparity - 1 are searched
  int census_window = 7;       ///< px, odd, census transform window (3, 5 or 7: at most 48 bits)
  int aggregation_window = 7;  ///< px, odd, box that sums the Hamming costs
  double p1 = 8.0;             ///< SGM penalty for a disparity change of 1, per unit block area
  double p2 = 32.0;            ///< SGM penalty for larger changes, per unit block area
  double uniqueness = 0.15;    ///< best cost must beat the runner-up (beyond +-1) by this fraction
  int lr_max_difference = 1;   ///< px, left-right consistency tolerance
  bool median = true;          ///< 3x3 median filter of the valid disparities
  int threads = 1;             ///< threads that share a frame; the result does not depend on it
};

/// Checks the configuration; throws core::InputError("stereo.<key>", ...).
void validate(const StereoMatcherConfig& config);

/// The matcher with its working memory (two 16-bit cost volumes of width x height x
/// max_disparity), kept between frames so that repeated matching of one image size allocates
/// nothing. One per calling thread; it runs config.threads threads of its own per frame.
class StereoMatcher {
 public:
  explicit StereoMatcher(const StereoMatcherConfig& config);
  ~StereoMatcher();
  StereoMatcher(const StereoMatcher&) = delete;
  StereoMatcher& operator=(const StereoMatcher&) = delete;

  /// Replaces the configuration; the working memory stays.
  void set_config(const StereoMatcherConfig& config) { config_ = config; }
  const StereoMatcherConfig& config() const { return config_; }

  /// Disparity of every left-image pixel (left x minus right x, px, sub-pixel); invalid pixels
  /// (no unique match, inconsistent, near the border) are 0. Both images must have one size.
  /// The same images give the same bytes for every config.threads.
  std::vector<float> match(const GrayImage& left, const GrayImage& right);

 private:
  struct Workspace;
  StereoMatcherConfig config_;
  std::unique_ptr<Workspace> work_;
};

/// One-off matching with a temporary StereoMatcher.
std::vector<float> match_stereo(const GrayImage& left, const GrayImage& right,
                                const StereoMatcherConfig& config);

}  // namespace posetriage::sim
