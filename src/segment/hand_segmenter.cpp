#include "segment/hand_segmenter.hpp"

#include <algorithm>
#include <cmath>

#include "core/buffer_list.hpp"
#include "core/error.hpp"
#include "segment/finger_direction.hpp"
#include "segment/region_holes.hpp"

namespace sh {
namespace {

// Skin-on-skin stereo errors leave holes of a few pixels that survive the smoothing; a
// thumb-index ring is several per cent of the hand's area.
constexpr float kMaxHoleShare = 0.02f;

}  // namespace

HandSegmenter::HandSegmenter(int width, int height, float focal_baseline, const SegmenterConfig& config)
    : width_(width),
      height_(height),
      focal_baseline_(focal_baseline),
      config_(config),
      min_area_(std::max(1, static_cast<int>(config.min_area * width * height))),
      start_area_(std::max(1, static_cast<int>(config.start_area * width * height))),
      candidate_(width, height),
      mask_(width, height),
      depth_(width, height),
      p_hand_(width, height),
      box_rows_(width, height),
      labels_(static_cast<std::size_t>(width) * height),
      queue_(static_cast<std::size_t>(width) * height),
      area_(static_cast<std::size_t>(width) * height + 1),
      distance_(static_cast<std::size_t>(width) * height),
      boxes_(static_cast<std::size_t>(width) * height + 1),
      area_median_(static_cast<std::size_t>(width) * height + 1),
      join_(static_cast<std::size_t>(width) * height + 1),
      scratch_(static_cast<std::size_t>(width) * height) {
  if (!(focal_baseline > 0)) throw Error("hand segmenter: focal length x baseline must be positive");
  if (!(config.sigma_mm > 0)) throw Error("hand segmenter: sigma_d must be positive");
  if (!(config.join_mm >= 0) || !(config.join_front_mm >= 0))
    throw Error("hand segmenter: join_mm and join_front_mm must not be negative");
  if (!(config.finger_width > 0) || !(config.wrist_cut > 0))
    throw Error("hand segmenter: finger width and wrist cut must be positive");
}

const ImageU8& HandSegmenter::segment(const ImageU8& skin, const ImageF32& disparity, const ImageU8* no_depth) {
  const auto sized = [&](const auto& image) { return image.width == width_ && image.height == height_; };
  if (!sized(skin) || !sized(disparity) || (no_depth && !sized(*no_depth)))
    throw Error("hand segmenter: input size differs from " + std::to_string(width_) + "x" + std::to_string(height_));
  const std::size_t n = static_cast<std::size_t>(width_) * height_;
  for (std::size_t i = 0; i < n; ++i) {
    const float d = disparity.pixels[i];
    depth_.pixels[i] = d > 0 && !(no_depth && no_depth->pixels[i]) ? focal_baseline_ / d : -1.0f;
  }
  const bool following = found_;
  const bool look = !found_ || look_around_;
  look_around_ = switched_ = false;
  if (look) {
    const float start = start_depth(skin, disparity);
    if (!found_ && start < 0) {
      std::fill(mask_.pixels.begin(), mask_.pixels.end(), 0);
      std::fill(p_hand_.pixels.begin(), p_hand_.pixels.end(), 0.0f);
      return mask_;
    }
    switched_ = found_ && start > 0 && start < depth_mm_ - config_.sigma_mm;
    if (!found_) doubtful_ = lost_hand_mm_ > 0 && start > lost_hand_mm_ + config_.sigma_mm;
    if (switched_) doubtful_ = false;
    if (!found_ || switched_) depth_mm_ = start;
  }
  hand_candidates(skin, depth_mm_);
  const int hand = pick_region(disparity, depth_mm_);
  found_ = hand != 0;
  if (following && !found_ && !doubtful_) lost_hand_mm_ = depth_mm_;
  palm_radius_ = 0;
  if (found_) {
    join_touching(hand);
    cut_forearm(hand);
  }
  for (std::size_t i = 0; i < n; ++i) mask_.pixels[i] = found_ && labels_[i] == hand ? 255 : 0;
  if (found_) depth_mm_ = median_depth(hand);
  return mask_;
}

float HandSegmenter::start_depth(const ImageU8& skin, const ImageF32& disparity) {
  const auto likely = static_cast<std::uint8_t>(std::lround(config_.start_skin * 255));
  const std::size_t n = static_cast<std::size_t>(width_) * height_;
  for (std::size_t i = 0; i < n; ++i) candidate_.pixels[i] = skin.pixels[i] >= likely && depth_.pixels[i] > 0 ? 255 : 0;
  int region = pick_region(disparity, -1);
  if (region == 0) {
    hand_candidates(skin, -1);
    region = pick_region(disparity, -1);
  }
  return region == 0 ? -1.0f : median_depth(region);
}

void HandSegmenter::hand_candidates(const ImageU8& skin, float mu_mm) {
  const std::size_t n = static_cast<std::size_t>(width_) * height_;
  const float inv = 1.0f / (2 * config_.sigma_mm * config_.sigma_mm);
  for (std::size_t i = 0; i < n; ++i) {
    const float z = depth_.pixels[i];
    const float n_d = mu_mm < 0 ? 1.0f : std::exp(-(z - mu_mm) * (z - mu_mm) * inv);
    p_hand_.pixels[i] = z > 0 ? skin.pixels[i] * (1.0f / 255) * n_d : 0;
  }
  smooth(p_hand_);
  for (std::size_t i = 0; i < n; ++i)
    candidate_.pixels[i] = p_hand_.pixels[i] > config_.threshold && depth_.pixels[i] > 0 ? 255 : 0;
}

void HandSegmenter::distance_transform(int label) {
  const Box& b = boxes_[label];
  constexpr int kFar = 1 << 28;
  // Small holes (a share of the region before the cut) count as inside: a few missed
  // pixels in the palm would shrink its circle.
  for (int y = b.y0; y <= b.y1; ++y)
    for (int x = b.x0; x <= b.x1; ++x) {
      const int i = y * width_ + x;
      distance_[i] = labels_[i] == label ? kFar : 0;
    }
  fill_small_holes(distance_.data(), width_, b.x0, b.y0, b.x1, b.y1, kFar, kMaxHoleShare, queue_.data());
  auto at = [&](int x, int y) -> int {
    return x < b.x0 || x > b.x1 || y < b.y0 || y > b.y1 ? 0 : distance_[static_cast<std::size_t>(y) * width_ + x];
  };
  for (int y = b.y0; y <= b.y1; ++y)
    for (int x = b.x0; x <= b.x1; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * width_ + x;
      if (distance_[i])
        distance_[i] = std::min({kFar, at(x - 1, y) + 3, at(x, y - 1) + 3, at(x - 1, y - 1) + 4, at(x + 1, y - 1) + 4});
    }
  for (int y = b.y1; y >= b.y0; --y)
    for (int x = b.x1; x >= b.x0; --x) {
      const std::size_t i = static_cast<std::size_t>(y) * width_ + x;
      if (distance_[i])
        distance_[i] =
            std::min({distance_[i], at(x + 1, y) + 3, at(x, y + 1) + 3, at(x + 1, y + 1) + 4, at(x - 1, y + 1) + 4});
    }
}

void HandSegmenter::cut_forearm(int label) {
  distance_transform(label);
  const Box& b = boxes_[label];
  int best = -1;
  for (int y = b.y0; y <= b.y1; ++y)
    for (int x = b.x0; x <= b.x1; ++x) {
      const int d = distance_[static_cast<std::size_t>(y) * width_ + x];
      if (d > best) {
        best = d;
        palm_x_ = static_cast<float>(x);
        palm_y_ = static_cast<float>(y);
      }
    }
  palm_radius_ = best / 3.0f;
  // The arm lies opposite the fingers; with no fingers to tell (a fist) nothing is cut.
  float fx = 0, fy = 0;
  if (!finger_direction(distance_.data(), width_, b.x0, b.y0, b.x1 + 1, b.y1 + 1, palm_x_, palm_y_,
                        static_cast<float>(best), 1.0f / 3, config_.finger_width, fx, fy))
    return;
  const double ux = -fx, uy = -fy;
  const double cut = config_.wrist_cut * palm_radius_;
  for (int y = b.y0; y <= b.y1; ++y)
    for (int x = b.x0; x <= b.x1; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * width_ + x;
      if (labels_[i] == label && (x - palm_x_) * ux + (y - palm_y_) * uy > cut) labels_[i] = 0;
    }
}

// Box mean of radius r, the border replicated: rows into box_rows_, then columns back.
void HandSegmenter::smooth(ImageF32& image) {
  const int r = config_.smooth_radius;
  if (r == 0) return;
  const float norm = 1.0f / ((2 * r + 1) * (2 * r + 1));
  for (int y = 0; y < height_; ++y) {
    const float* in = image.row(y);
    float* out = box_rows_.row(y);
    float sum = 0;
    for (int x = -r - 1; x < r; ++x) sum += in[std::clamp(x, 0, width_ - 1)];
    for (int x = 0; x < width_; ++x) {
      sum += in[std::min(x + r, width_ - 1)] - in[std::max(x - r - 1, 0)];
      out[x] = sum;
    }
  }
  for (int x = 0; x < width_; ++x) {
    float sum = 0;
    for (int y = -r - 1; y < r; ++y) sum += box_rows_.at(x, std::clamp(y, 0, height_ - 1));
    for (int y = 0; y < height_; ++y) {
      sum += box_rows_.at(x, std::min(y + r, height_ - 1)) - box_rows_.at(x, std::max(y - r - 1, 0));
      image.at(x, y) = sum * norm;
    }
  }
}

int HandSegmenter::pick_region(const ImageF32& disparity, float target) {
  const std::size_t n = static_cast<std::size_t>(width_) * height_;
  std::fill(labels_.begin(), labels_.end(), 0);
  regions_ = 0;
  for (std::size_t seed = 0; seed < n; ++seed) {
    if (!candidate_.pixels[seed] || labels_[seed]) continue;
    const int label = ++regions_;
    std::size_t head = 0, tail = 0;
    queue_[tail++] = static_cast<int>(seed);
    labels_[seed] = label;
    const float* d = disparity.pixels.data();
    while (head < tail) {
      const int i = queue_[head++];
      const int x = i % width_, y = i / width_;
      for (const int j : {x > 0 ? i - 1 : -1, x + 1 < width_ ? i + 1 : -1, y > 0 ? i - width_ : -1,
                          y + 1 < height_ ? i + width_ : -1})
        if (j >= 0 && candidate_.pixels[j] && !labels_[j] &&
            std::abs(d[j] - d[i]) <= config_.max_step * std::max(d[i], d[j]) + 1) {
          labels_[j] = label;
          queue_[tail++] = j;
        }
    }
    area_[label] = static_cast<int>(tail);
    Box box{width_, height_, -1, -1};
    for (std::size_t k = 0; k < tail; ++k) {
      const int x = queue_[k] % width_, y = queue_[k] / width_;
      box = {std::min(box.x0, x), std::min(box.y0, y), std::max(box.x1, x), std::max(box.y1, y)};
    }
    boxes_[label] = box;
  }
  // Among the regions within sigma_d of the target depth (at the start: of the nearest
  // region large enough to be a hand), the largest: fingertips split off by a stereo
  // error do not win over the hand.
  const int floor = target < 0 ? start_area_ : min_area_;
  float nearest = 1e9f;
  for (int label = 1; label <= regions_; ++label) {
    area_median_[label] = area_[label] >= floor ? median_depth(label) : -1.0f;
    if (area_median_[label] > 0) nearest = std::min(nearest, area_median_[label]);
  }
  if (target < 0) target = nearest;
  int best = 0;
  for (int label = 1; label <= regions_; ++label)
    if (area_median_[label] > 0 && std::abs(area_median_[label] - target) <= config_.sigma_mm &&
        (best == 0 || area_[label] > area_[best]))
      best = label;
  return best;
}

void HandSegmenter::join_touching(int label) {
  std::fill(join_.begin(), join_.begin() + regions_ + 1, 0);
  join_[label] = 1;
  const float depth = median_depth(label);
  // Bits smaller than P_hand's smoothing box are below the mask's resolution.
  const int smallest_part = (2 * config_.smooth_radius + 1) * (2 * config_.smooth_radius + 1);
  // Each joined region's box is swept once: its pixels take the hand's label and its
  // neighbours are decided.
  int head = 0, tail = 0;
  queue_[tail++] = label;
  while (head < tail) {
    const int region = queue_[head++];
    const Box b = boxes_[region];
    for (int y = b.y0; y <= b.y1; ++y)
      for (int x = b.x0; x <= b.x1; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * width_ + x;
        if (labels_[i] != region) continue;
        labels_[i] = label;
        for (const std::size_t j : {x > 0 ? i - 1 : i, x + 1 < width_ ? i + 1 : i, y > 0 ? i - width_ : i,
                                    y + 1 < height_ ? i + width_ : i}) {
          const int other = labels_[j];
          if (other == 0 || join_[other]) continue;
          const float behind = (area_median_[other] > 0 ? area_median_[other] : median_depth(other)) - depth;
          const bool part =
              area_[other] >= smallest_part && behind <= config_.join_mm && -behind <= config_.join_front_mm;
          join_[other] = part ? 1 : -1;
          if (!part) continue;
          queue_[tail++] = other;
          const Box& o = boxes_[other];
          Box& hand = boxes_[label];
          hand = {std::min(hand.x0, o.x0), std::min(hand.y0, o.y0), std::max(hand.x1, o.x1), std::max(hand.y1, o.y1)};
        }
      }
  }
}

float HandSegmenter::median_depth(int label) {
  std::size_t count = 0;
  const Box& b = boxes_[label];
  for (int y = b.y0; y <= b.y1; ++y)
    for (int x = b.x0; x <= b.x1; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * width_ + x;
      if (labels_[i] == label && depth_.pixels[i] > 0) scratch_[count++] = depth_.pixels[i];
    }
  if (count == 0) return 1e9f;
  std::nth_element(scratch_.begin(), scratch_.begin() + count / 2, scratch_.begin() + count);
  return scratch_[count / 2];
}

void HandSegmenter::account(BufferList& buffers) const {
  auto section = buffers.section("segmenter");
  buffers.add("masks", heap_bytes(candidate_) + heap_bytes(mask_));
  buffers.add("depth and P(hand)",
              heap_bytes(depth_) + heap_bytes(p_hand_) + heap_bytes(box_rows_) + heap_bytes(scratch_));
  buffers.add("labels and distances",
              heap_bytes(labels_) + heap_bytes(queue_) + heap_bytes(area_) + heap_bytes(distance_));
  buffers.add("regions", heap_bytes(boxes_) + heap_bytes(area_median_) + heap_bytes(join_));
}

}  // namespace sh
