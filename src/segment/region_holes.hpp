#pragma once

namespace sh {

// Holes of a region that are small enough to be missed pixels rather than real gaps (a
// thumb-index ring, the space between fingers) become part of it, so that a distance
// transform over the result is not shrunk by them. In the box [x0, x1] x [y0, y1] of a
// buffer in full-image layout, region pixels hold `inside` (positive) and the rest 0 on
// entry. The outside is what reaches the box's border through non-region pixels,
// 8-connected (the complement of a 4-connected region: two fingers touching at a corner
// leave the gap between them open); every other component of non-region pixels with at
// most max_hole_share of the region's area is set to `inside`. `queue` holds one int
// per box pixel.
void fill_small_holes(int* buffer, int stride, int x0, int y0, int x1, int y1, int inside, float max_hole_share,
                      int* queue);

}  // namespace sh
