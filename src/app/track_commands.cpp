// Tracking on STB-layout sequences, measured the way the paper does (eval-track), and its
// Fig. 8-style curves (track-plot).
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <vector>

#include "app/commands.hpp"
#include "app/progress.hpp"
#include "core/error.hpp"
#include "input/stb.hpp"
#include "pipeline/hand_pipeline.hpp"

namespace sh::app {
namespace {

namespace fs = std::filesystem;

constexpr int kLowMm = 20, kHighMm = 50;  // the paper's curve and the PCK AUC range

// Joint errors of one run: per frame the maximum and the mean over the 21 joints, and
// every joint error for the 3D PCK.
struct RunErrors {
  std::vector<float> max_mm, mean_mm, joint_mm;
  void add(const HandJoints& estimate, const HandJoints& truth) {
    float worst = 0, sum = 0;
    for (int j = 0; j < track::kJoints; ++j) {
      const float e =
          std::hypot(estimate[j][0] - truth[j][0], estimate[j][1] - truth[j][1], estimate[j][2] - truth[j][2]);
      worst = std::max(worst, e), sum += e;
      joint_mm.push_back(e);
    }
    max_mm.push_back(worst);
    mean_mm.push_back(sum / track::kJoints);
  }
  static double below(const std::vector<float>& v, double x) {
    return v.empty()
               ? 0.0
               : static_cast<double>(std::count_if(v.begin(), v.end(), [x](float e) { return e < x; })) / v.size();
  }
  double frames_below(double x) const { return below(max_mm, x); }
  double pck(double x) const { return below(joint_mm, x); }
  double pck_auc() const {
    double sum = 0;
    for (int x = kLowMm; x <= kHighMm; ++x) sum += pck(x);
    return sum / (kHighMm - kLowMm + 1);
  }
  double mean() const {
    double sum = 0;
    for (float e : mean_mm) sum += e;
    return mean_mm.empty() ? 0.0 : sum / mean_mm.size();
  }
};

struct Spread {
  double mean = 0, sd = 0;
};
template <typename F>
Spread spread(const std::vector<RunErrors>& runs, F value) {
  Spread s;
  for (const RunErrors& r : runs) s.mean += value(r);
  s.mean /= runs.size();
  for (const RunErrors& r : runs) s.sd += (value(r) - s.mean) * (value(r) - s.mean);
  s.sd = runs.size() > 1 ? std::sqrt(s.sd / (runs.size() - 1)) : 0.0;
  return s;
}

ImageF32 depth_from_u16(const ImageU16& depth) {
  ImageF32 out(depth.width, depth.height);
  for (std::size_t i = 0; i < out.pixels.size(); ++i) out.pixels[i] = depth.pixels[i];
  return out;
}

// Disparity from the active depth, for the segmenter when the depth input is GT.
void disparity_from_depth(const ImageF32& depth, float focal_baseline, ImageF32& disparity) {
  for (std::size_t i = 0; i < depth.pixels.size(); ++i)
    disparity.pixels[i] = depth.pixels[i] > 0 ? focal_baseline / depth.pixels[i] : -1.0f;
}

}  // namespace

void add_eval_track(CLI::App& app) {
  auto* cmd = app.add_subcommand("eval-track", "3D hand tracking on an STB-layout sequence against its joint labels");
  struct Args {
    std::vector<std::string> dirs;
    std::string depth = "constrained", mask = "proposed", tracker = "icppso", start = "labels", hand = "left";
    std::string csv, prefix, aggregation = kHandAggregation;
    int runs = 5, frames = 0, threads = 2, restart_every = 0, edge_step = SemiGlobalConfig{}.edge_step;
    std::uint64_t seed = 1;
    bool no_smoothing = false;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("SEQ_DIR", a->dirs, "ROOT/images/SEQ (labels in ROOT/labels); several: their frames pooled")
      ->required();
  cmd->add_option("--depth", a->depth, "gt (active depth), constrained or traditional (stereo)")
      ->check(CLI::IsMember({"gt", "constrained", "traditional"}))
      ->capture_default_str();
  cmd->add_option("--mask", a->mask, "gt (manual), proposed (trained skin model) or generic (Jones & Rehg)")
      ->check(CLI::IsMember({"gt", "proposed", "generic"}))
      ->capture_default_str();
  cmd->add_option("--tracker", a->tracker, "icppso or pso")
      ->check(CLI::IsMember({"icppso", "pso"}))
      ->capture_default_str();
  cmd->add_option("--start", a->start, "labels (the first frame's labelled pose) or search (from the segmented hand)")
      ->check(CLI::IsMember({"labels", "search"}))
      ->capture_default_str();
  cmd->add_option("--hand", a->hand, "left or right")->check(CLI::IsMember({"left", "right"}))->capture_default_str();
  cmd->add_option("--runs", a->runs, "Runs with different seeds")->capture_default_str();
  cmd->add_option("--seed", a->seed, "Seed of the first run")->capture_default_str();
  cmd->add_option("--frames", a->frames, "Frames to track (0 = all)");
  cmd->add_option(
      "--restart-every", a->restart_every,
      "With --start search: the tracker searches afresh every N frames (0 = never), to measure the search at "
      "many starts; the segmentation and stereo window keep following the hand");
  cmd->add_option("--threads", a->threads, "Stereo worker threads")->capture_default_str();
  add_aggregation_option(*cmd, a->aggregation);
  add_edge_step_option(*cmd, a->edge_step);
  cmd->add_flag("--no-smoothing", a->no_smoothing, "Report the raw joints only (smoothing off)");
  cmd->add_option("--csv", a->csv, "Write the curves here (threshold_mm, frames_below, pck: mean and sd over runs)");
  cmd->callback([a] {
    if (a->runs < 1) throw Error("--runs must be at least 1");
    if (a->restart_every < 0) throw Error("--restart-every must not be negative");
    if (a->restart_every > 0 && a->start != "search") throw Error("--restart-every needs --start search");
    const track::Handedness side = a->hand == "left" ? track::Handedness::left : track::Handedness::right;
    // Active depth is clean: the thresholds that tell a right fit from a wrong one are
    // tighter there than on stereo depth.
    track::TrackerConfig config = a->depth == "gt" ? track::TrackerConfig::for_active_depth() : track::TrackerConfig{};
    if (a->tracker == "pso") config = config.as_pso();
    config.smoothing = !a->no_smoothing;
    config.validate();
    const StereoKind stereo = a->depth == "traditional" ? StereoKind::traditional : StereoKind::constrained;
    std::vector<RunErrors> smoothed(a->runs), raw(a->runs);
    double shared_seconds = 0, track_seconds = 0;
    long evaluations = 0;
    for (const std::string& dir : a->dirs) {
      StbReplay replay(dir);
      const StereoRig& rig = replay.rig();
      const int limit = a->frames > 0 ? std::min(a->frames, replay.frames()) : replay.frames();
      if (limit == 0) throw Error("'" + dir + "' has no labelled frames");
      SkinModel skin = a->mask == "generic" ? SkinModel::generic() : SkinModel();
      if (a->mask == "proposed") skin = train_skin_model(training_dir(dir), nullptr);
      // One pipeline sees the images; every run's tracker gets the same mask and depth.
      StereoConfig stereo_config = hand_stereo_config(rig, -1, 0, a->threads, aggregation_named(a->aggregation));
      stereo_config.semi_global.edge_step = a->edge_step;
      HandPipeline pipeline(rig, stereo_config, stereo, skin, config, side);
      std::vector<std::unique_ptr<track::Tracker>> trackers;
      for (int r = 0; r < a->runs; ++r) {
        track::TrackerConfig c = config;
        c.seed = a->seed + r;
        trackers.push_back(std::make_unique<track::Tracker>(HandPipeline::camera(rig), c, side));
      }
      ImageF32 gt_depth, gt_disparity(rig.width, rig.height);
      const float focal_baseline = rig.fx * rig.baseline_mm;
      ProgressBar bar(fs::path(dir).filename().string(), limit);
      for (int n = 0; n < limit; ++n) {
        const StereoFrame* f = replay.next();
        if (!f) break;
        const auto t0 = std::chrono::steady_clock::now();
        if (a->mask != "gt") pipeline.skin(f->left);
        const ImageF32* disparity = nullptr;
        const ImageF32* depth = nullptr;
        if (a->depth == "gt") {
          if (!f->has_depth) throw Error("frame " + std::to_string(n) + " of '" + dir + "' has no SK_depth");
          gt_depth = depth_from_u16(f->depth_mm);
          disparity_from_depth(gt_depth, focal_baseline, gt_disparity);
          disparity = &gt_disparity, depth = &gt_depth;
        } else {
          disparity = &pipeline.disparity(f->left, f->right);
          depth = &pipeline.depth_from_disparity(*disparity);
        }
        if (a->mask == "gt" && !f->has_mask)
          throw Error("frame " + std::to_string(n) + " of '" + dir + "' has no GT mask");
        const ImageU8& mask = a->mask == "gt" ? f->mask : pipeline.segment(*disparity);
        if (a->depth != "gt") pipeline.follow_hand(mask, *disparity);
        if (n == 0 && a->start == "labels") {
          float scale = 1;
          const track::Pose start = track::fit_to_joints(f->joints, &scale, side);
          for (auto& t : trackers) t->start_from(start, scale);
        }
        if (a->restart_every > 0 && n > 0 && n % a->restart_every == 0)
          for (auto& t : trackers) t->reset();
        const auto t1 = std::chrono::steady_clock::now();
        for (int r = 0; r < a->runs; ++r) {
          const track::TrackResult& result = trackers[r]->track(mask, *depth);
          smoothed[r].add(result.smoothed, f->joints);
          raw[r].add(result.joints, f->joints);
          evaluations += result.cost_evaluations;
        }
        const auto t2 = std::chrono::steady_clock::now();
        shared_seconds += std::chrono::duration<double>(t1 - t0).count();
        track_seconds += std::chrono::duration<double>(t2 - t1).count();
        bar.update(n + 1);
      }
    }
    const int frames = static_cast<int>(raw[0].max_mm.size());
    // fps of one run: the images' stages once, one tracker (file reading left out).
    const double per_frame = (shared_seconds + track_seconds / a->runs) / frames;
    const std::string restarts = a->restart_every > 0 ? " every " + std::to_string(a->restart_every) + " frames" : "";
    std::printf("%s%s: %d frames, depth %s, mask %s, %s, start %s%s, %d runs, %.0f cost evaluations per frame\n",
                a->dirs[0].c_str(), a->dirs.size() > 1 ? " and others" : "", frames, a->depth.c_str(), a->mask.c_str(),
                a->tracker.c_str(), a->start.c_str(), restarts.c_str(), a->runs,
                static_cast<double>(evaluations) / frames / a->runs);
    auto report = [&](const char* name, const std::vector<RunErrors>& runs) {
      const Spread auc = spread(runs, [](const RunErrors& r) { return r.pck_auc(); });
      const Spread b20 = spread(runs, [](const RunErrors& r) { return r.frames_below(kLowMm); });
      const Spread b50 = spread(runs, [](const RunErrors& r) { return r.frames_below(kHighMm); });
      const Spread mean = spread(runs, [](const RunErrors& r) { return r.mean(); });
      std::printf(
          "%-9s PCK AUC(20-50) %.3f +- %.3f; frames with max error < 20 mm %.3f +- %.3f, < 50 mm %.3f +- %.3f; "
          "mean joint error %.1f +- %.1f mm\n",
          name, auc.mean, auc.sd, b20.mean, b20.sd, b50.mean, b50.sd, mean.mean, mean.sd);
    };
    report("raw", raw);
    if (!a->no_smoothing) report("smoothed", smoothed);
    const std::vector<RunErrors>& output = a->no_smoothing ? raw : smoothed;
    std::printf("frames below x mm (max joint error), x = %d..%d:", kLowMm, kHighMm);
    for (int x = kLowMm; x <= kHighMm; x += 5)
      std::printf(" %d:%.3f", x, spread(output, [x](const RunErrors& r) { return r.frames_below(x); }).mean);
    std::printf("\n");
    if (!a->csv.empty()) {
      std::ofstream csv(a->csv);
      if (!csv) throw Error("cannot write '" + a->csv + "'");
      csv << "threshold_mm,frames_below,frames_below_sd,pck,pck_sd\n";
      for (int x = kLowMm; x <= kHighMm; ++x) {
        const Spread fb = spread(output, [x](const RunErrors& r) { return r.frames_below(x); });
        const Spread pck = spread(output, [x](const RunErrors& r) { return r.pck(x); });
        csv << x << ',' << fb.mean << ',' << fb.sd << ',' << pck.mean << ',' << pck.sd << '\n';
      }
      std::printf("wrote %s\n", a->csv.c_str());
    }
    std::printf("auc20_50=%.4f below20=%.4f below50=%.4f mean_mm=%.2f fps=%.2f\n",
                spread(output, [](const RunErrors& r) { return r.pck_auc(); }).mean,
                spread(output, [](const RunErrors& r) { return r.frames_below(kLowMm); }).mean,
                spread(output, [](const RunErrors& r) { return r.frames_below(kHighMm); }).mean,
                spread(output, [](const RunErrors& r) { return r.mean(); }).mean, 1.0 / per_frame);
  });
}

void add_track_plot(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("track-plot",
                         "The paper's Fig. 8 as SVG: fraction of frames whose maximum joint error is below x mm, one "
                         "curve per eval-track CSV");
  auto csvs = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>();
  auto title = std::make_shared<std::string>();
  cmd->add_option("CSV", *csvs, "eval-track --csv files; the legend is each file's name")->required();
  cmd->add_option("-o,--out", *out, "SVG to write")->required();
  cmd->add_option("--title", *title, "Title above the plot");
  cmd->callback([=] {
    std::size_t longest = 0;
    for (const std::string& csv : *csvs) longest = std::max(longest, fs::path(csv).stem().string().size());
    const int right = 50 + 7 * static_cast<int>(longest);  // legend: about 7 px per character
    const int w = 440 + right, h = 420, left = 60, top = 40, bottom = 50;
    const int pw = w - left - right, ph = h - top - bottom;
    auto px = [&](double x) { return left + pw * (x - kLowMm) / (kHighMm - kLowMm); };
    auto py = [&](double y) { return top + ph * (1 - y); };
    std::ostringstream svg;
    svg << "<svg xmlns='http://www.w3.org/2000/svg' width='" << w << "' height='" << h
        << "' font-family='sans-serif' font-size='12'>\n<rect width='100%' height='100%' fill='white'/>\n";
    svg << "<text x='" << left << "' y='24' font-size='14'>" << *title << "</text>\n";
    for (int x = kLowMm; x <= kHighMm; x += 5)
      svg << "<line x1='" << px(x) << "' y1='" << py(0) << "' x2='" << px(x) << "' y2='" << py(1)
          << "' stroke='#ddd'/><text x='" << px(x) - 8 << "' y='" << py(0) + 18 << "'>" << x << "</text>\n";
    for (int k = 0; k <= 10; k += 2)
      svg << "<line x1='" << px(kLowMm) << "' y1='" << py(k / 10.0) << "' x2='" << px(kHighMm) << "' y2='"
          << py(k / 10.0) << "' stroke='#ddd'/><text x='" << left - 30 << "' y='" << py(k / 10.0) + 4 << "'>"
          << k / 10.0 << "</text>\n";
    svg << "<text x='" << left + pw / 2 - 80 << "' y='" << h - 12 << "'>maximum joint error threshold (mm)</text>\n";
    svg << "<text x='14' y='" << top + ph / 2 + 60 << "' transform='rotate(-90 14 " << top + ph / 2 + 60
        << ")'>fraction of frames</text>\n";
    static const char* colours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e",
                                    "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};
    for (std::size_t c = 0; c < csvs->size(); ++c) {
      std::ifstream in((*csvs)[c]);
      if (!in) throw Error("cannot read '" + (*csvs)[c] + "'");
      std::string line;
      std::getline(in, line);
      if (line.rfind("threshold_mm,frames_below", 0) != 0) throw Error("'" + (*csvs)[c] + "' is not an eval-track CSV");
      std::ostringstream points;
      int count = 0;
      while (std::getline(in, line)) {
        double x = 0, y = 0;
        char comma = 0;
        std::istringstream row(line);
        if (!(row >> x >> comma >> y) || comma != ',') throw Error("'" + (*csvs)[c] + "': bad row '" + line + "'");
        points << px(x) << ',' << py(y) << ' ';
        ++count;
      }
      if (count == 0) throw Error("'" + (*csvs)[c] + "' has no rows");
      const char* colour = colours[c % 8];
      svg << "<polyline fill='none' stroke-width='2' stroke='" << colour << "' points='" << points.str() << "'/>\n";
      svg << "<line x1='" << w - right + 10 << "' y1='" << top + 10 + 20 * c << "' x2='" << w - right + 30 << "' y2='"
          << top + 10 + 20 * c << "' stroke-width='2' stroke='" << colour << "'/><text x='" << w - right + 36 << "' y='"
          << top + 14 + 20 * c << "'>" << fs::path((*csvs)[c]).stem().string() << "</text>\n";
    }
    svg << "</svg>\n";
    std::ofstream file(*out);
    if (!file || !(file << svg.str())) throw Error("cannot write '" + *out + "'");
    std::printf("wrote %s\n", out->c_str());
  });
}

}  // namespace sh::app
