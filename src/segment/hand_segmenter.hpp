#pragma once
#include <cstdint>
#include <vector>

#include "image/image.hpp"

namespace sh {

class BufferList;

// The paper's hand segmentation (Sec. 4.3): P_hand(c, d) = P_skin(c) N(d; mu_d, sigma_d),
// N with peak 1, mu_d the hand's depth in the previous frame, hand pixel where P_hand >
// threshold. P_hand is averaged over a small box first: sensor noise scatters a pixel's
// colour over neighbouring histogram bins. The hand is the largest connected region of
// hand pixels whose median depth lies within sigma_d of mu_d; neighbours connect only
// where the disparity is continuous, so a hand in front of skin-coloured things stays
// apart from them; parts touching it within join_mm behind its median depth, or
// join_front_mm in front of it, join it (in front of a hand, a touching skin part is its
// own thumb or a finger towards the camera; behind it, as often the body). With
// no previous frame (start, or the hand was lost) mu_d is the median depth of the largest
// region of likely skin (P_skin >= start_skin) near the nearest hand-sized one. Where no
// hand-sized region is that likely (a background in the skin's colours keeps P_skin on
// the hand low), the start falls back to the mask's rule with N = 1 (no depth prior). It
// comes second because alone it started the generic model on skin-coloured backgrounds.
// A start beyond sigma_d behind the hand it lost (the face behind a hand that left the
// view) is doubtful. Asked to look around, it applies the start's rule while following
// too, and takes the start's region when it lies beyond sigma_d in front of the followed
// one: the hand is the nearest skin.
//
// The forearm is skin at the hand's depth too, but not hand (and it pulls a tracker off
// the palm). The palm is the region's inscribed circle (centre and radius from its
// distance transform, small holes filled); the fingers are the thin parts outside it
// (inscribed radius under finger_width palm radii), and the arm lies the other way: the
// region is cut wrist_cut palm radii from the centre in that direction. The wrist lies
// about 1.3 radii out, but the circle moves with the pose, and a cut at one radius also
// took the heel of the hand. With no fingers in view (a fist) nothing is cut.
struct SegmenterConfig {
  float sigma_mm = 150;
  float threshold = 0.1f;
  float start_skin = 0.25f;
  float min_area = 0.0015f;   // of the image, for a region to count as a hand
  float start_area = 0.005f;  // the same when there is no previous hand
  float max_step = 0.06f;     // relative disparity (depth) jump that separates regions
  float join_mm = 60;         // touching parts this close in median depth are one hand
  float join_front_mm = 150;  // the same for parts nearer the camera
  int smooth_radius = 2;      // box over which P_hand is averaged
  float finger_width = 0.5f;  // inscribed radius under which a part is a finger, in palm radii
  float wrist_cut = 2.0f;     // palm centre to the wrist line, in palm radii
};

class HandSegmenter {
 public:
  // focal_baseline = fx * baseline (px mm): depth = focal_baseline / disparity.
  HandSegmenter(int width, int height, float focal_baseline, const SegmenterConfig& config = {});

  // P_skin in 1/255 steps, disparity in px (< 0 = invalid). Returns the hand mask (255).
  // `no_depth` (optional, 255) marks pixels whose disparity is a guess
  // (ConstrainedStereo::unsupported): they are neither hand nor likely skin.
  const ImageU8& segment(const ImageU8& skin, const ImageF32& disparity, const ImageU8* no_depth = nullptr);

  // The next segment() also looks for a nearer hand (the start's rule).
  void look_around() { look_around_ = true; }
  // The last segment() left the followed region for a nearer one.
  bool switched() const { return switched_; }
  // The region followed is what a start took behind the hand it lost, and no nearer one
  // was taken since.
  bool doubtful() const { return doubtful_; }
  bool found() const { return found_; }
  float hand_depth_mm() const { return depth_mm_; }
  void reset() {
    found_ = doubtful_ = false;
    lost_hand_mm_ = -1;
  }
  const ImageU8& mask() const { return mask_; }
  void account(BufferList& buffers) const;
  const ImageF32& hand_probability() const { return p_hand_; }  // P_hand, smoothed; 0 when no start was found
  // The hand's inscribed circle in the mask (pixels); radius 0 when no hand was found.
  float palm_x() const { return palm_x_; }
  float palm_y() const { return palm_y_; }
  float palm_radius() const { return palm_radius_; }

 private:
  // 4-connected regions of candidate_; returns the largest region (label >= 1) of at
  // least min_area_ pixels (start_area_ when target < 0) whose median depth lies within
  // sigma_d of `target` (target < 0: of the nearest such region), 0 if none.
  int pick_region(const ImageF32& disparity, float target);
  // The start's region (the nearest large one of likely skin, else of skin by the mask's
  // rule) and its median depth; -1 if there is none.
  float start_depth(const ImageU8& skin, const ImageF32& disparity);
  // P_hand (smoothed) into p_hand_ and its pixels above threshold into candidate_;
  // mu_mm < 0: N = 1, no depth prior.
  void hand_candidates(const ImageU8& skin, float mu_mm);
  // Regions of at least P_hand's smoothing box that touch `label` or a part already
  // joined, with a median depth within join_mm of label's, become part of it: a step in
  // the disparity (a thumb lying across the palm, read a few px off) splits the hand's
  // own parts as it splits the hand from things behind it.
  void join_touching(int label);
  float median_depth(int label);
  void cut_forearm(int label);
  // Chamfer (3-4) distance to the nearest pixel outside `label` and its small holes, in
  // 1/3 px, inside its box.
  void distance_transform(int label);
  void smooth(ImageF32& image);

  int width_, height_;
  float focal_baseline_;
  SegmenterConfig config_;
  int min_area_, start_area_;
  ImageU8 candidate_, mask_;
  ImageF32 depth_, p_hand_, box_rows_;
  std::vector<int> labels_, queue_, area_, distance_;
  struct Box {
    int x0, y0, x1, y1;  // inclusive
  };
  std::vector<Box> boxes_;          // per region
  std::vector<float> area_median_;  // per region, -1 if too small
  std::vector<std::int8_t> join_;   // per region: 0 not seen, 1 joined, -1 kept apart
  std::vector<float> scratch_;
  int regions_ = 0;
  bool found_ = false;
  bool look_around_ = false, switched_ = false, doubtful_ = false;
  float lost_hand_mm_ = -1;  // the depth of the last hand lost while not doubtful
  float depth_mm_ = 0;
  float palm_x_ = 0, palm_y_ = 0, palm_radius_ = 0;
};

}  // namespace sh
