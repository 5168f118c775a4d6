#pragma once

// The integer inner loops of the semi-global matcher (sim/stereo_matcher.cpp), each over a band
// of rows or columns so that the matcher can split a frame between threads. Cost volumes are
// [y][x][d], disparity innermost, so that every loop over d vectorises.

#include <cstddef>
#include <cstdint>

namespace posetriage::sim::stereo {

using Cost = std::uint16_t;

/// Census codes of rows [v0, v1) of a w x h image: one bit per window pixel, set where it is
/// darker than the centre; pixels whose window leaves the image get code 0 and valid 0.
void census_rows(const std::uint8_t* image, int w, int h, int window, int v0, int v1,
                 std::uint64_t* codes, std::uint8_t* valid);

/// Working memory of one thread for aggregate_rows and the path kernels.
struct RowScratch {
  Cost* ring = nullptr;         ///< (2 r + 2) rows of w x D horizontal box sums
  Cost* raw = nullptr;          ///< w x D Hamming costs of one row
  Cost* right = nullptr;        ///< 3 x (w + D): a row's right codes, reversed and zero
                                ///< padded, as three planes of 16-bit words
  Cost* right_valid = nullptr;  ///< w + D: 0xffff where `right` holds a valid code
  Cost* path = nullptr;         ///< 2 x chunk x (D + 2) path costs of the previous pixels
};

/// Everything the band kernels need to know about one frame.
struct Volume {
  int w = 0, h = 0, D = 0;
  int r = 0;                   ///< half the aggregation window
  Cost no_match = 0;           ///< cost of a match with an invalid census code
  Cost p1 = 0, p2 = 0;         ///< SGM penalties, scaled to the aggregated cost
  Cost* aggregated = nullptr;  ///< w x h x D box sums of the Hamming costs
  Cost* total = nullptr;       ///< w x h x D sum of the four path costs
};

/// Rows [y0, y1) of the aggregated cost (box sums clamped at the image border) from the census
/// codes, and their left-to-right plus right-to-left path costs into `total` (stored, not added).
void aggregate_and_horizontal_paths(const Volume& volume, const std::uint64_t* code_left,
                                    const std::uint8_t* valid_left, const std::uint64_t* code_right,
                                    const std::uint8_t* valid_right, int y0, int y1,
                                    RowScratch& scratch);

/// Columns [x0, x1): adds the top-to-bottom and bottom-to-top path costs to `total`, `chunk`
/// columns at a time.
void vertical_paths(const Volume& volume, int x0, int x1, int chunk, RowScratch& scratch);

/// Winner of one cost curve s[0 .. reach): the first lowest cost, the lowest cost more than
/// one disparity away from it (0xffff if there is none), and the aggregated costs at the
/// winner and its two neighbours (0 beyond the curve's ends), for the sub-pixel fit.
struct Winner {
  int best = 0;
  Cost best_cost = 0;
  Cost second = 0xffff;
  Cost around[3] = {0, 0, 0};
};

/// The winners of every pixel x of a row of the SGM sum (curve at total + x D, reach
/// min(D, x + 1)) and of every right-image pixel xr (the diagonal total[(xr + d) D + d], reach
/// min(D, w - xr)), with the aggregated costs round them from the same places of `aggregated`;
/// `keys` (w) and `costs` (2 w) are working memory.
void row_winners(const Cost* total, const Cost* aggregated, int w, int D, Winner* left,
                 Winner* right, std::uint32_t* keys, Cost* costs);

}  // namespace posetriage::sim::stereo
