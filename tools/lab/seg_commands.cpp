// Hand segmentation on STB-layout sequences: the skin model's training and eval-seg.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "core/error.hpp"
#include "eval/colormap.hpp"
#include "eval/hand_error.hpp"
#include "eval/mask_agreement.hpp"
#include "image/contact_sheet.hpp"
#include "image/png_io.hpp"
#include "input/stb.hpp"
#include "lab/commands.hpp"
#include "segment/hand_segmenter.hpp"
#include "skin/skin_model.hpp"
#include "stereo/constrained_stereo.hpp"
#include "stereo/disparity_window.hpp"
#include "stereo/hand_stereo.hpp"
#include "stereo/semi_global.hpp"

namespace sh::lab {

namespace fs = std::filesystem;

namespace {

// "MAE px (share of the pixels)"
std::string mae_and_share(const HandDisparityError& e, const HandDisparityError::Group& g) {
  char text[48];
  std::snprintf(text, sizeof text, "%.2f px (%.0f %%)", g.mae(), 100.0 * e.share(g));
  return text;
}

}  // namespace

namespace {

struct EvalSegArgs {
  std::string dir;
  std::string stereo_kind = "constrained";
  std::string aggregation = kHandAggregation;
  std::string skin_kind = "trained";
  int frames = 0;
  int step = 1;
  int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::string save;
  std::string window_fit = "slide";
  ConstrainedConfig pulls;
  int edge_step = SemiGlobalConfig{}.edge_step;
};

SkinModel eval_seg_skin(const EvalSegArgs& a) {
  if (a.skin_kind == "generic") return SkinModel::generic();
  if (a.skin_kind != "trained") return SkinModel();  // gt: the masks stand in for P_skin
  MaskAgreement foreground;
  const std::string training = training_dir(a.dir);
  const SkinModel skin = train_skin_model(training, [&](const StereoFrame& f, const ImageU8& fg) {
    if (f.has_mask) foreground.add(fg, f.mask);
  });
  std::printf("skin model trained on %s (background subtraction F1 against GT %.3f)\n", training.c_str(),
              foreground.f1());
  return skin;
}

// The live path's stages on replayed frames: P_skin (or the GT mask), stereo, hand mask,
// and the search window following the hand.
class SegmentationRun {
 public:
  SegmentationRun(const EvalSegArgs& a, const StereoRig& rig) : a_(a), skin_(eval_seg_skin(a)) {
    config_ = hand_stereo_config(rig, -1, 0, a.threads, aggregation_named(a.aggregation));
    config_.semi_global.edge_step = a.edge_step;
    if (constrained())
      constrained_ = std::make_unique<ConstrainedStereo>(config_, a.pulls);
    else
      traditional_ = std::make_unique<TraditionalStereo>(config_);
    segmenter_ = std::make_unique<HandSegmenter>(config_.width, config_.height, rig.fx * rig.baseline_mm);
    window_ =
        std::make_unique<DisparityWindow>(config_, a.window_fit == "narrow" ? WindowFit::narrow : WindowFit::slide);
    p_skin_ = ImageU8(config_.width, config_.height);
  }

  // The frame's hand mask; disparity() and first_pass() are the frame's after it.
  const ImageU8& segment(const StereoFrame& f) {
    if (a_.skin_kind == "gt")
      p_skin_.pixels = f.mask.pixels;
    else
      skin_.lookup(f.left, p_skin_);
    disparity_ = constrained() ? &constrained_->compute(f.left, f.right, p_skin_)
                               : &traditional_->compute(f.left, f.right).disparity;
    const ImageU8* no_depth = constrained() ? &constrained_->unsupported() : nullptr;
    const ImageU8& mask = a_.skin_kind == "gt" ? f.mask : segmenter_->segment(p_skin_, *disparity_, no_depth);
    const SearchWindow next = window_->follow(mask, *disparity_);
    if (constrained()) {
      constrained_->set_window(next.min_disparity, next.num_disparities);
      constrained_->set_hand_floor(window_->hand_floor());
    } else {
      traditional_->set_window(next.min_disparity, next.num_disparities);
    }
    return mask;
  }
  const ImageF32& disparity() const { return *disparity_; }
  const ImageU8& p_skin() const { return p_skin_; }
  const StereoResult& first_pass() const {
    return constrained() ? constrained_->traditional() : traditional_->result();
  }

 private:
  bool constrained() const { return a_.stereo_kind == "constrained"; }

  const EvalSegArgs& a_;
  SkinModel skin_;
  StereoConfig config_;
  std::unique_ptr<TraditionalStereo> traditional_;
  std::unique_ptr<ConstrainedStereo> constrained_;
  std::unique_ptr<HandSegmenter> segmenter_;
  std::unique_ptr<DisparityWindow> window_;
  ImageU8 p_skin_;
  const ImageF32* disparity_ = nullptr;
};

struct SegScores {
  double iou_sum = 0;
  double mae_sum = 0;
  int evaluated = 0;
  MaskAgreement total;
  HandDisparityError errors;
};

void print_seg_scores(const EvalSegArgs& a, const SegScores& s) {
  std::printf("%s: %d frames, %s stereo, %s skin model\n", a.dir.c_str(), s.evaluated, a.stereo_kind.c_str(),
              a.skin_kind.c_str());
  std::printf("mask precision %.3f recall %.3f; GT hand pixels off by > 2 px: %.2f %%\n", s.total.precision(),
              s.total.recall(), 100.0 * s.errors.share_bad2());
  using E = HandDisparityError;
  const E& e = s.errors;
  std::printf(
      "hand error by first-pass flag: consistent %s, occluded %s, unstable %s, both %s\n",
      mae_and_share(e, e.by_flag(E::Flag::consistent)).c_str(), mae_and_share(e, e.by_flag(E::Flag::occluded)).c_str(),
      mae_and_share(e, e.by_flag(E::Flag::unstable)).c_str(), mae_and_share(e, e.by_flag(E::Flag::both)).c_str());
  std::printf(
      "hand error by distance to the silhouette (or the image border): 1 px %s, 2-3 px %s, farther %s; "
      "mean signed %+.2f px\n",
      mae_and_share(e, e.by_band(E::Band::edge)).c_str(), mae_and_share(e, e.by_band(E::Band::near_edge)).c_str(),
      mae_and_share(e, e.by_band(E::Band::inside)).c_str(), e.mean_signed());
  std::printf("iou=%.4f hand_mae_px=%.3f\n", s.iou_sum / s.evaluated, s.mae_sum / s.evaluated);
}

void eval_seg(const EvalSegArgs& a) {
  if (a.step < 1) throw Error("--step must be at least 1");
  StbReplay replay(a.dir);
  SegmentationRun run(a, replay.rig());
  const int limit = a.frames > 0 ? std::min(a.frames, replay.frames()) : replay.frames();
  SegScores s;
  for (int n = 0; n < limit; ++n) {
    const StereoFrame* f = replay.next();
    if (!f) break;
    if (!f->has_mask || !f->has_disparity)
      throw Error("frame " + std::to_string(n) + " of '" + a.dir + "' has no GT mask or disparity");
    const ImageU8& mask = run.segment(*f);
    if (n % a.step) continue;
    MaskAgreement frame;
    frame.add(mask, f->mask);
    s.total.add(mask, f->mask);
    if (!a.save.empty()) {
      fs::create_directories(a.save);
      write_png(a.save + "/skin_" + std::to_string(n) + ".png", run.p_skin());
      write_png(a.save + "/hand_" + std::to_string(n) + ".png", mask);
    }
    const StereoResult& first = run.first_pass();
    s.mae_sum += s.errors.add(run.disparity(), f->disparity, f->mask, first.occluded, first.unstable);
    s.iou_sum += frame.iou();
    ++s.evaluated;
  }
  if (s.evaluated == 0) throw Error("no frames evaluated");
  print_seg_scores(a, s);
}

}  // namespace

void add_eval_seg(CLI::App& app) {
  auto* cmd = app.add_subcommand("eval-seg", "Hand segmentation of an STB-layout sequence against its GT masks");
  auto a = std::make_shared<EvalSegArgs>();
  add_pull_options(*cmd, a->pulls);
  add_edge_step_option(*cmd, a->edge_step);
  cmd->add_option("--save", a->save, "Write P_skin and the hand mask of each evaluated frame here");
  cmd->add_option("SEQ_DIR", a->dir,
                  "ROOT/images/SEQ (with mask_i.png; the skin model trains on ROOT/images/<B>Training)")
      ->required();
  cmd->add_option("--stereo", a->stereo_kind, "traditional or constrained")
      ->check(CLI::IsMember({"traditional", "constrained"}))
      ->capture_default_str();
  cmd->add_option("--skin", a->skin_kind, "trained, generic (Jones & Rehg) or gt (the GT mask: manual segmentation)")
      ->check(CLI::IsMember({"trained", "generic", "gt"}))
      ->capture_default_str();
  add_aggregation_option(*cmd, a->aggregation);
  cmd->add_option("--frames", a->frames, "Frames to run (0 = all)");
  cmd->add_option("--step", a->step,
                  "Score every step-th frame (every frame is segmented: the search window and the hand's depth "
                  "follow the hand as in the live path)")
      ->capture_default_str();
  cmd->add_option("--threads", a->threads, "Stereo worker threads")->capture_default_str();
  cmd->add_option("--window", a->window_fit,
                  "slide: the search window keeps its width (the paper's); narrow: as narrow as the hand needs, "
                  "as in the live path")
      ->check(CLI::IsMember({"slide", "narrow"}))
      ->capture_default_str();
  cmd->callback([a] { eval_seg(*a); });
}

void add_seg_figure(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("seg-figure",
                         "The paper's Fig. 7 per sequence: colour | P_skin generic | P_skin trained | traditional "
                         "disparity | constrained disparity | P_hand | segmented hand disparity");
  auto dirs = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>();
  auto frame = std::make_shared<int>(0);
  auto aggregation = std::make_shared<std::string>(kHandAggregation);
  auto edge_step = std::make_shared<int>(SemiGlobalConfig{}.edge_step);
  cmd->add_option("SEQ_DIR", *dirs, "ROOT/images/SEQ, one row each")->required();
  add_aggregation_option(*cmd, *aggregation);
  add_edge_step_option(*cmd, *edge_step);
  cmd->add_option("-o,--out", *out, "PNG to write")->required();
  cmd->add_option("--frame", *frame, "Frame shown (the segmentation runs from frame 0 up to it)")
      ->capture_default_str();
  cmd->callback([=] {
    std::vector<ImageU8> rows;
    for (const std::string& dir : *dirs) {
      StbReplay replay(dir);
      const StereoRig& rig = replay.rig();
      StereoConfig config = hand_stereo_config(rig, -1, 0, 2, aggregation_named(*aggregation));
      config.semi_global.edge_step = *edge_step;
      const SkinModel generic = SkinModel::generic();
      const SkinModel trained = train_skin_model(training_dir(dir));
      TraditionalStereo traditional(config);
      ConstrainedStereo constrained(config);
      HandSegmenter segmenter(config.width, config.height, rig.fx * rig.baseline_mm);
      DisparityWindow window(config, WindowFit::slide);
      ImageU8 p_generic(config.width, config.height), p_trained(config.width, config.height);
      const StereoFrame* f = nullptr;
      for (int n = 0; n <= *frame; ++n) {
        f = replay.next();
        if (!f) throw Error("'" + dir + "' has no frame " + std::to_string(*frame));
        trained.lookup(f->left, p_trained);
        const ImageF32& disparity = constrained.compute(f->left, f->right, p_trained);
        const SearchWindow next =
            window.follow(segmenter.segment(p_trained, disparity, &constrained.unsupported()), disparity);
        if (n == *frame) break;  // the figure's frame keeps the window it was matched in
        constrained.set_window(next.min_disparity, next.num_disparities);
        constrained.set_hand_floor(window.hand_floor());
      }
      generic.lookup(f->left, p_generic);
      const float lo = static_cast<float>(config.min_disparity);
      const float hi = static_cast<float>(config.min_disparity + config.num_disparities - 1);
      ImageF32 hand = constrained.disparity();
      for (std::size_t i = 0; i < hand.pixels.size(); ++i)
        if (!segmenter.mask().pixels[i]) hand.pixels[i] = -1;
      ImageU8 p_hand(config.width, config.height);
      for (std::size_t i = 0; i < p_hand.pixels.size(); ++i)
        p_hand.pixels[i] = static_cast<std::uint8_t>(
            std::lround(255 * std::clamp(segmenter.hand_probability().pixels[i], 0.0f, 1.0f)));
      const ImageU8 tiles[7] = {f->left,
                                grey_to_rgb(p_generic),
                                grey_to_rgb(p_trained),
                                colourise_disparity(traditional.compute(f->left, f->right).disparity, lo, hi),
                                colourise_disparity(constrained.disparity(), lo, hi),
                                grey_to_rgb(p_hand),
                                colourise_disparity(hand, lo, hi)};
      ImageU8 row(7 * config.width / 2, config.height / 2, 3);
      for (int t = 0; t < 7; ++t) paste(row, half_size(tiles[t]), t * config.width / 2, 0);
      rows.push_back(std::move(row));
    }
    ImageU8 sheet(rows[0].width, static_cast<int>(rows.size()) * rows[0].height, 3);
    for (std::size_t r = 0; r < rows.size(); ++r) paste(sheet, rows[r], 0, static_cast<int>(r) * rows[0].height);
    write_png(*out, sheet);
    std::printf("wrote %s\n", out->c_str());
  });
}

}  // namespace sh::lab
