// Hand segmentation on STB-layout sequences: the skin model's training and eval-seg.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "app/commands.hpp"
#include "core/error.hpp"
#include "eval/colormap.hpp"
#include "eval/hand_error.hpp"
#include "image/contact_sheet.hpp"
#include "image/png_io.hpp"
#include "input/stb.hpp"
#include "segment/hand_segmenter.hpp"
#include "skin/skin_model.hpp"
#include "stereo/constrained_stereo.hpp"
#include "stereo/disparity_window.hpp"
#include "stereo/semi_global.hpp"

namespace sh::app {

namespace fs = std::filesystem;

// images/B1Counting -> images/B1Training: the background's training sequence beside it.
std::string training_dir(const std::string& sequence_dir) {
  fs::path dir = fs::path(sequence_dir).lexically_normal();
  if (dir.filename().empty()) dir = dir.parent_path();
  const std::string name = dir.filename().string();
  if (name.size() < 2 || name[0] != 'B') throw Error("cannot tell the background of sequence '" + name + "'");
  return (dir.parent_path() / (name.substr(0, 2) + "Training")).string();
}

namespace {

// "MAE px (share of the pixels)"
std::string mae_and_share(const HandDisparityError& e, const HandDisparityError::Group& g) {
  char text[48];
  std::snprintf(text, sizeof text, "%.2f px (%.0f %%)", g.mae(), 100.0 * e.share(g));
  return text;
}

}  // namespace

SkinModel train_skin_model(const std::string& training, double* foreground_f1) {
  StbReplay replay(training);
  return train_skin_model(replay, replay.frames(), "training sequence '" + training + "'", foreground_f1);
}

void add_eval_seg(CLI::App& app) {
  auto* cmd = app.add_subcommand("eval-seg", "Hand segmentation of an STB-layout sequence against its GT masks");
  auto dir = std::make_shared<std::string>();
  auto stereo_kind = std::make_shared<std::string>("constrained");
  auto aggregation = std::make_shared<std::string>(kHandAggregation);
  auto skin_kind = std::make_shared<std::string>("trained");
  auto frames = std::make_shared<int>(0);
  auto step = std::make_shared<int>(1);
  auto threads = std::make_shared<int>(static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  auto save = std::make_shared<std::string>();
  auto window_fit = std::make_shared<std::string>("slide");
  auto pulls = std::make_shared<ConstrainedConfig>();
  add_pull_options(*cmd, *pulls);
  auto edge_step = std::make_shared<int>(SemiGlobalConfig{}.edge_step);
  add_edge_step_option(*cmd, *edge_step);
  cmd->add_option("--save", *save, "Write P_skin and the hand mask of each evaluated frame here");
  cmd->add_option("SEQ_DIR", *dir,
                  "ROOT/images/SEQ (with mask_i.png; the skin model trains on ROOT/images/<B>Training)")
      ->required();
  cmd->add_option("--stereo", *stereo_kind, "traditional or constrained")
      ->check(CLI::IsMember({"traditional", "constrained"}))
      ->capture_default_str();
  cmd->add_option("--skin", *skin_kind, "trained, generic (Jones & Rehg) or gt (the GT mask: manual segmentation)")
      ->check(CLI::IsMember({"trained", "generic", "gt"}))
      ->capture_default_str();
  add_aggregation_option(*cmd, *aggregation);
  cmd->add_option("--frames", *frames, "Frames to run (0 = all)");
  cmd->add_option("--step", *step,
                  "Score every step-th frame (every frame is segmented: the search window and the hand's depth "
                  "follow the hand as in the live path)")
      ->capture_default_str();
  cmd->add_option("--threads", *threads, "Stereo worker threads")->capture_default_str();
  cmd->add_option("--window", *window_fit,
                  "slide: the search window keeps its width (the paper's); narrow: as narrow as the hand needs, "
                  "as in the live path")
      ->check(CLI::IsMember({"slide", "narrow"}))
      ->capture_default_str();
  cmd->callback([=] {
    if (*step < 1) throw Error("--step must be at least 1");
    StbReplay replay(*dir);
    const StereoRig& rig = replay.rig();
    SkinModel skin;
    if (*skin_kind == "trained") {
      double f1 = 0;
      skin = train_skin_model(training_dir(*dir), &f1);
      std::printf("skin model trained on %s (background subtraction F1 against GT %.3f)\n", training_dir(*dir).c_str(),
                  f1);
    } else if (*skin_kind == "generic") {
      skin = SkinModel::generic();
    }
    StereoConfig config = hand_stereo_config(rig, -1, 0, *threads, aggregation_named(*aggregation));
    config.semi_global.edge_step = *edge_step;
    const bool constrained = *stereo_kind == "constrained";
    std::unique_ptr<TraditionalStereo> traditional;
    std::unique_ptr<ConstrainedStereo> constrained_stereo;
    if (constrained)
      constrained_stereo = std::make_unique<ConstrainedStereo>(config, *pulls);
    else
      traditional = std::make_unique<TraditionalStereo>(config);
    HandSegmenter segmenter(config.width, config.height, rig.fx * rig.baseline_mm);
    DisparityWindow window(config, *window_fit == "narrow" ? WindowFit::narrow : WindowFit::slide);
    ImageU8 p_skin(config.width, config.height);
    const int limit = *frames > 0 ? std::min(*frames, replay.frames()) : replay.frames();
    double iou_sum = 0, mae_sum = 0;
    int evaluated = 0;
    MaskAgreement total;
    HandDisparityError errors;
    for (int n = 0; n < limit; ++n) {
      const StereoFrame* f = replay.next();
      if (!f) break;
      if (!f->has_mask || !f->has_disparity)
        throw Error("frame " + std::to_string(n) + " of '" + *dir + "' has no GT mask or disparity");
      if (*skin_kind == "gt")
        p_skin.pixels = f->mask.pixels;
      else
        skin.lookup(f->left, p_skin);
      const ImageF32& disparity = constrained ? constrained_stereo->compute(f->left, f->right, p_skin)
                                              : traditional->compute(f->left, f->right).disparity;
      const ImageU8* no_depth = constrained ? &constrained_stereo->unsupported() : nullptr;
      const ImageU8& mask = *skin_kind == "gt" ? f->mask : segmenter.segment(p_skin, disparity, no_depth);
      const SearchWindow next = window.follow(mask, disparity);
      if (constrained) {
        constrained_stereo->set_window(next.min_disparity, next.num_disparities);
        constrained_stereo->set_hand_floor(window.hand_floor());
      } else {
        traditional->set_window(next.min_disparity, next.num_disparities);
      }
      if (n % *step) continue;
      MaskAgreement a;
      a.add(mask, f->mask);
      total.add(mask, f->mask);
      if (!save->empty()) {
        fs::create_directories(*save);
        write_png(*save + "/skin_" + std::to_string(n) + ".png", p_skin);
        write_png(*save + "/hand_" + std::to_string(n) + ".png", mask);
      }
      const StereoResult& first = constrained ? constrained_stereo->traditional() : traditional->result();
      mae_sum += errors.add(disparity, f->disparity, f->mask, first.occluded, first.unstable);
      iou_sum += a.iou();
      ++evaluated;
    }
    if (evaluated == 0) throw Error("no frames evaluated");
    std::printf("%s: %d frames, %s stereo, %s skin model\n", dir->c_str(), evaluated, stereo_kind->c_str(),
                skin_kind->c_str());
    std::printf("mask precision %.3f recall %.3f; GT hand pixels off by > 2 px: %.2f %%\n", total.precision(),
                total.recall(), 100.0 * errors.share_bad2());
    using E = HandDisparityError;
    std::printf("hand error by first-pass flag: consistent %s, occluded %s, unstable %s, both %s\n",
                mae_and_share(errors, errors.by_flag(E::Flag::consistent)).c_str(),
                mae_and_share(errors, errors.by_flag(E::Flag::occluded)).c_str(),
                mae_and_share(errors, errors.by_flag(E::Flag::unstable)).c_str(),
                mae_and_share(errors, errors.by_flag(E::Flag::both)).c_str());
    std::printf(
        "hand error by distance to the silhouette (or the image border): 1 px %s, 2-3 px %s, farther %s; "
        "mean signed %+.2f px\n",
        mae_and_share(errors, errors.by_band(E::Band::edge)).c_str(),
        mae_and_share(errors, errors.by_band(E::Band::near_edge)).c_str(),
        mae_and_share(errors, errors.by_band(E::Band::inside)).c_str(), errors.mean_signed());
    std::printf("iou=%.4f hand_mae_px=%.3f\n", iou_sum / evaluated, mae_sum / evaluated);
  });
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
      const SkinModel trained = train_skin_model(training_dir(dir), nullptr);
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

}  // namespace sh::app
