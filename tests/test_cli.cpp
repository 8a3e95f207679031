// The binaries on bad input: a clear message naming the problem and a non-zero exit.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "cli_helpers.hpp"
#include "image/png_io.hpp"
#include "notify_socket.hpp"

using namespace sh_cli_test;

namespace {

const std::string tsukuba = kData + "/middlebury/tsukuba/";
const std::string teddy = kData + "/middlebury/teddy/";

// A loopback UDP port nobody holds; "0" when none could be had.
std::string free_udp_port() {
  const int probe = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t size = sizeof a;
  const bool bound = ::bind(probe, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
                     ::getsockname(probe, reinterpret_cast<sockaddr*>(&a), &size) == 0;
  ::close(probe);
  return bound ? std::to_string(ntohs(a.sin_port)) : "0";
}

TEST_F(Cli, StereoWritesColourAndSixteenBitPngs) {
  const Outcome r =
      run("stereo " + tsukuba + "left.png " + tsukuba + "right.png -o " + path("d.png") + " --num-disp 16");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(std::filesystem::exists(path("d.png")));
  EXPECT_TRUE(std::filesystem::exists(path("d.x16.png")));
}

TEST_F(Cli, EvalStereoEndsWithTheScriptLine) {
  const Outcome r = lab("eval-stereo " + tsukuba + " --guide grey --radius 4");
  ASSERT_EQ(r.status, 0) << r.output;
  const auto last = r.output.substr(r.output.rfind("nonocc="));
  double a, b, c;
  EXPECT_EQ(std::sscanf(last.c_str(), "nonocc=%lf all=%lf disc=%lf\n", &a, &b, &c), 3) << last;
}

TEST_F(Cli, MismatchedSizes) {
  expect_failure(run("stereo " + tsukuba + "left.png " + teddy + "right.png -o " + path("d.png")), "sizes differ");
}

TEST_F(Cli, EmptyFile) {
  std::ofstream(path("empty.png")).close();
  expect_failure(run("stereo " + path("empty.png") + " " + tsukuba + "right.png -o " + path("d.png")), "not a PNG");
}

TEST_F(Cli, MissingFile) {
  expect_failure(run("stereo " + path("nope.png") + " " + tsukuba + "right.png -o " + path("d.png")), "nope.png");
}

TEST_F(Cli, TruncatedPng) {
  std::ifstream in(tsukuba + "left.png", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  std::ofstream(path("cut.png"), std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  expect_failure(run("stereo " + path("cut.png") + " " + tsukuba + "right.png -o " + path("d.png")), "cut.png");
}

TEST_F(Cli, DisparityRangeWiderThanTheImage) {
  expect_failure(run("stereo " + tsukuba + "left.png " + tsukuba + "right.png -o " + path("d.png") +
                     " --min-disp 300 --num-disp 96"),
                 "wider than the image");
}

TEST_F(Cli, BadOptionValues) {
  const std::string pair = "stereo " + tsukuba + "left.png " + tsukuba + "right.png -o " + path("d.png");
  expect_failure(run(pair + " --num-disp 20"), "num-disp");
  expect_failure(run(pair + " --census 9by7"), "--census");
  expect_failure(run(pair + " --census 8x7"), "census window");
  expect_failure(run(pair + " --radius -2"), "radius");
  expect_failure(run(pair + " --eps 0"), "eps");
  expect_failure(run(pair + " --guide purple"), "guide");
  expect_failure(run(pair + " --radius abc"), "radius");
  expect_failure(lab("eval-stereo " + path("nowhere")), "does not exist");
}

TEST_F(Cli, UnknownSceneNeedsAScale) {
  std::filesystem::create_directories(path("mystery"));
  expect_failure(lab("eval-stereo " + path("mystery")), "--scale");
}

TEST_F(Cli, HelpOnEverySubcommand) {
  for (const char* sub : {"run", "train", "demo", "stereo", "listen", "send", "command"}) {
    const Outcome r = run(std::string(sub) + " --help");
    EXPECT_EQ(r.status, 0) << sub;
    EXPECT_NE(r.output.find("Usage"), std::string::npos) << sub << ": " << r.output;
  }
  for (const char* sub : {"synth", "synth-sheet", "eval-stereo", "eval-hand-stereo", "eval-seg", "seg-figure",
                          "eval-track", "track-plot"}) {
    const Outcome r = lab(std::string(sub) + " --help");
    EXPECT_EQ(r.status, 0) << sub;
    EXPECT_NE(r.output.find("Usage"), std::string::npos) << sub << ": " << r.output;
  }
}

TEST_F(Cli, TheProductLeavesTheLabToolsOut) {
  expect_failure(run("eval-seg " + path("s")), "A subcommand is required");
  expect_failure(lab("run --frames 3"), "A subcommand is required");
}

}  // namespace

namespace {

TEST_F(Cli, SynthBadOptions) {
  const std::string out = " -o " + path("synth");
  expect_failure(lab("synth --background B7" + out), "unknown background 'B7'");
  expect_failure(lab("synth --poses dancing" + out), "unknown pose set 'dancing'");
  expect_failure(lab("synth --width 0" + out), "camera size 0x480");
  expect_failure(lab("synth --baseline -60" + out), "baseline must be positive");
  expect_failure(lab("synth --frames 0" + out), "--frames must be at least 1");
  expect_failure(lab("synth --rig kinect" + out), "unknown rig 'kinect'");
  expect_failure(lab("synth --hand both" + out), "--hand must be left or right");
  expect_failure(lab("synth-sheet --background B1,B0 -o " + path("s.png")), "unknown background 'B0'");
  EXPECT_FALSE(std::filesystem::exists(path("synth") + "/images"));
}

TEST_F(Cli, CalibrateBadInputs) {
  if (kLab.empty() || lab("calibrate --help").status != 0) GTEST_SKIP() << "no stereohand-lab calibrate (OpenCV)";
  expect_failure(lab("calibrate " + path("one.png")), "give a folder of left*/right* images");
  expect_failure(lab("calibrate --board 9by6 " + dir_.string()), "--board expects");
  expect_failure(lab("calibrate " + dir_.string()), "no left*/right* image pairs");
  expect_failure(lab("calibrate " + path("a.png") + " " + path("b.png")), "a.png: cannot read the image");
}

TEST_F(Cli, SynthSameSeedSameBytes) {
  const std::string opts = " --background B3 --poses random --frames 2 --training-frames 2 --rig rpi --seed 5";
  for (const char* d : {"a", "b"}) {
    const Outcome r = lab("synth" + opts + " -o " + path(d));
    ASSERT_EQ(r.status, 0) << r.output;
  }
  ASSERT_EQ(
      lab("synth --background B3 --poses random --frames 2 --no-training --rig rpi --seed 6 -o " + path("c")).status,
      0);
  int files = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir_ / "a")) {
    if (!e.is_regular_file()) continue;
    const auto rel = std::filesystem::relative(e.path(), dir_ / "a");
    EXPECT_EQ(slurp(e.path()), slurp(dir_ / "b" / rel)) << rel;
    ++files;
  }
  EXPECT_EQ(files, 2 * (2 * 6 + 1) + 3 * 2);  // two sequences of 2 frames, rig.txt, 3 label files each
  EXPECT_TRUE(std::filesystem::exists(dir_ / "a" / "images" / "B3Training" / "BB_left_1.png"));
  EXPECT_NE(slurp(dir_ / "a" / "images" / "B3Random" / "BB_left_0.png"),
            slurp(dir_ / "c" / "images" / "B3Random" / "BB_left_0.png"));
  // The stereo evaluation reads what the generator wrote.
  const Outcome e = lab("eval-hand-stereo " + path("a") + "/images/B3Random");
  EXPECT_EQ(e.status, 0) << e.output;
  EXPECT_NE(e.output.find("hand_mae_px="), std::string::npos) << e.output;
}

}  // namespace

namespace {

double field(const std::string& out, const std::string& name) {
  const auto at = out.rfind(name + "=");
  return at == std::string::npos ? -1.0 : std::stod(out.substr(at + name.size() + 1));
}

// A short synthetic B1 sequence: the trained skin model finds the hand, and the
// constrained stereo gets the hand's mask and disparity closer than the traditional one,
// and with its default semi-global last pass closer than with the paper's guided filter
// (measured: hand MAE 1.15 against 1.30 px; 1.29 without the colour edges).
TEST_F(Cli, EvalSegOnAShortSyntheticSequence) {
  ASSERT_EQ(lab("synth --background B1 --frames 3 --training-frames 20 -o " + path("s")).status, 0);
  const std::string seq = path("s") + "/images/B1Counting";
  const Outcome t = lab("eval-seg " + seq + " --stereo traditional");
  const Outcome c = lab("eval-seg " + seq + " --stereo constrained");
  ASSERT_EQ(t.status, 0) << t.output;
  ASSERT_EQ(c.status, 0) << c.output;
  const std::string last = c.output.substr(c.output.rfind("iou="));
  EXPECT_EQ(last.find("iou="), 0u);
  EXPECT_NE(last.find(" hand_mae_px="), std::string::npos) << last;
  EXPECT_GE(field(t.output, "iou"), 0.8) << t.output;
  EXPECT_GE(field(c.output, "iou"), 0.85) << c.output;  // the goal
  EXPECT_GT(field(c.output, "iou"), field(t.output, "iou"));
  EXPECT_LT(field(c.output, "hand_mae_px"), field(t.output, "hand_mae_px"));
  EXPECT_LT(field(c.output, "hand_mae_px"), 3.0);
  // The error's breakdown is printed (its arithmetic is HandDisparityError's test).
  EXPECT_NE(c.output.find("hand error by first-pass flag: consistent "), std::string::npos) << c.output;
  EXPECT_NE(c.output.find("hand error by distance to the silhouette"), std::string::npos) << c.output;
  // The pulls reach the stereo: without them nothing constrains the last pass.
  const Outcome free = lab("eval-seg " + seq + " --alpha 0 --beta 0 --hold 0");
  ASSERT_EQ(free.status, 0) << free.output;
  EXPECT_NE(field(free.output, "hand_mae_px"), field(c.output, "hand_mae_px")) << free.output;
  expect_failure(lab("eval-seg " + seq + " --alpha -1"), "--alpha");
  // So does the edge step of the semi-global last pass (16 by default; 0 leaves the colour out).
  const Outcome no_edges = lab("eval-seg " + seq + " --edge-step 0");
  ASSERT_EQ(no_edges.status, 0) << no_edges.output;
  EXPECT_NE(field(no_edges.output, "hand_mae_px"), field(c.output, "hand_mae_px")) << no_edges.output;
  expect_failure(lab("eval-seg " + seq + " --edge-step 300"), "--edge-step");
  const Outcome guided = lab("eval-seg " + seq + " --aggregation guided");
  ASSERT_EQ(guided.status, 0) << guided.output;
  EXPECT_GE(field(guided.output, "iou"), 0.85) << guided.output;
  EXPECT_LT(field(c.output, "hand_mae_px"), field(guided.output, "hand_mae_px")) << guided.output;
  expect_failure(lab("eval-seg " + seq + " --aggregation sgm"), "--aggregation");
  // Without its training sequence beside it, the trained model cannot be made.
  std::filesystem::remove_all(path("s") + "/images/B1Training");
  expect_failure(lab("eval-seg " + seq), "B1Training");
  expect_failure(lab("eval-seg " + seq + " --skin painted"), "--skin");
}

}  // namespace

namespace {

TEST_F(Cli, EvalTrackOnAShortSyntheticSequence) {
  ASSERT_EQ(lab("synth --background B2 --subject stb --frames 6 --training-frames 20 -o " + path("s")).status, 0);
  const std::string seq = path("s") + "/images/B2Counting";
  const Outcome gt = lab("eval-track " + seq + " --depth gt --mask gt --start labels --runs 2 --csv " + path("gt.csv"));
  ASSERT_EQ(gt.status, 0) << gt.output;
  const std::string last = gt.output.substr(gt.output.rfind("auc20_50="));
  for (const char* key : {"auc20_50=", " below20=", " below50=", " mean_mm=", " fps="})
    EXPECT_NE(last.find(key), std::string::npos) << key << ": " << last;
  EXPECT_GE(field(gt.output, "auc20_50"), 0.95) << gt.output;
  EXPECT_LT(field(gt.output, "mean_mm"), 10.0) << gt.output;
  const Outcome proposed = lab("eval-track " + seq + " --runs 1 --start labels");
  ASSERT_EQ(proposed.status, 0) << proposed.output;
  EXPECT_GE(field(proposed.output, "below50"), 0.8) << proposed.output;
  // 31 thresholds, 20..50 mm, and a plot of them.
  std::ifstream csv(path("gt.csv"));
  int rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, 32);
  const Outcome plot = lab("track-plot " + path("gt.csv") + " -o " + path("fig.svg"));
  ASSERT_EQ(plot.status, 0) << plot.output;
  EXPECT_NE(slurp(path("fig.svg")).find("<polyline"), std::string::npos);
  expect_failure(lab("track-plot " + path("fig.svg") + " -o " + path("x.svg")), "not an eval-track CSV");
  expect_failure(lab("eval-track " + seq + " --tracker sgd"), "--tracker");
  expect_failure(lab("eval-track " + seq + " --runs 0"), "--runs");
  // The edge step reaches the tracked depth (2.82 mm against 2.88 without the edges).
  const Outcome no_edges = lab("eval-track " + seq + " --runs 1 --edge-step 0");
  ASSERT_EQ(no_edges.status, 0) << no_edges.output;
  EXPECT_NE(field(no_edges.output, "mean_mm"), field(proposed.output, "mean_mm")) << no_edges.output;
  // Searching afresh every 2 frames costs more evaluations than searching once.
  auto evaluations = [](const std::string& out) {
    const std::size_t end = out.find(" cost evaluations per frame");
    EXPECT_NE(end, std::string::npos) << out;
    return end == std::string::npos ? 0.0 : std::stod(out.substr(out.rfind(' ', end - 1) + 1));
  };
  const std::string search = "eval-track " + seq + " --depth gt --mask gt --runs 1 --start search";
  const Outcome once = lab(search);
  const Outcome restarted = lab(search + " --restart-every 2");
  ASSERT_EQ(once.status, 0) << once.output;
  ASSERT_EQ(restarted.status, 0) << restarted.output;
  EXPECT_NE(restarted.output.find("start search every 2 frames"), std::string::npos) << restarted.output;
  EXPECT_GT(evaluations(once.output), 0);
  EXPECT_GT(evaluations(restarted.output), 1.5 * evaluations(once.output)) << once.output << restarted.output;
  expect_failure(lab("eval-track " + seq + " --start labels --restart-every 2"), "--restart-every");
  expect_failure(lab(search + " --restart-every -1"), "--restart-every");
}

// The paper's Fig. 7: a row of seven half-size panels per sequence; the edge step reaches
// its constrained stereo.
TEST_F(Cli, SegFigureDrawsARowOfSevenPanelsPerSequence) {
  const std::string quarter = " --width 320 --height 240 --fx 411.4 --fy 411.4";
  ASSERT_EQ(lab("synth --background B1 --frames 1 --training-frames 20" + quarter + " -o " + path("s")).status, 0);
  const std::string seq = path("s") + "/images/B1Counting";
  const std::string figure = "seg-figure " + seq + " " + seq + " --frame 0";
  const Outcome r = lab(figure + " -o " + path("f.png"));
  ASSERT_EQ(r.status, 0) << r.output;
  const sh::ImageU8 image = sh::read_png_rgb(path("f.png"));
  EXPECT_EQ(image.width, 7 * 160);
  EXPECT_EQ(image.height, 2 * 120);
  ASSERT_EQ(lab(figure + " --edge-step 0 -o " + path("f0.png")).status, 0);
  EXPECT_NE(slurp(path("f.png")), slurp(path("f0.png")));
  expect_failure(lab(figure + " --edge-step 300 -o " + path("x.png")), "--edge-step");
  expect_failure(lab("seg-figure " + seq + " --frame 9 -o " + path("x.png")), "has no frame 9");
}

TEST_F(Cli, RunTracksTheLiveSyntheticScene) {
  // Half-size images (and focal length) keep it quick under the sanitizers.
  const Outcome r = run(
      "run --frames 3 --training-frames 10 --width 320 --height 240 --fx 411.4 --fy 411.4 --overlay " + path("o.png"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("3 frames,"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("mean joint error"), std::string::npos) << r.output;
  EXPECT_TRUE(std::filesystem::exists(path("o.png")));
  expect_failure(run("run --input camera0"), "--input must be synth, stb:DIR, v4l2:DEVICE");
  expect_failure(run("run --input libcamera"), "libcamera:A or libcamera:A,B");
  expect_failure(run("run --frames 3 --overlay-frame 9"), "past the last frame");
  expect_failure(run("run --background B9"), "unknown background 'B9'");
  expect_failure(run("run --beta inf"), "--beta: must be a finite number >= 0");
  expect_failure(run("run --alpha 1x"), "--alpha: must be a finite number >= 0");
  expect_failure(run("run --hold -1"), "--hold: must be a finite number >= 0");
  expect_failure(run("run --input stb:" + path("nowhere")), "nowhere");
}

// The start-up memory report, the board's limit on it, and OS settings that cannot be
// had: a warning naming why, and the run goes on.
TEST_F(Cli, RunReportsItsMemoryAndWhatItCouldNotSet) {
  const std::string small =
      "run --frames 1 --training-frames 5 --width 320 --height 240 --fx 411.4 --fy 411.4 "
      "--overlay " +
      path("o.png");
  const Outcome r = run(small + " --cpus 1000 --worker-cpus 1000");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("warning: threads on CPUs 1000: not done: sched_setaffinity: Invalid argument"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("memory: input "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(", link 0 KiB, profile "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(", pipeline "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(" of the board's 1024.0 MiB\n"), std::string::npos) << r.output;  // host-emulated's
  EXPECT_NE(r.output.find("\nmemory: pipeline "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(" MiB  stereo: semi-global: path sums\n"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("warning: stereo workers (0: the frame loop's thread): worker 0 not on CPU 1000 "
                          "(pthread_setaffinity_np: Invalid argument), worker 1 not on CPU 1000"),
            std::string::npos)
      << r.output;
  expect_failure(run(small + " --memory-limit 1"), "is over the board's limit of 1.0 MiB (--memory-limit)");
  expect_failure(run(small + " --realtime 100"), "--realtime");
}

// Paths that are no cameras, checked before any training; the device listing on a folder
// without video nodes and on one whose node is a plain file.
TEST_F(Cli, CameraInputThatIsNoCamera) {
  expect_failure(run("run --input v4l2:/dev/null"), "/dev/null is not a V4L2 device");
  std::ofstream(path("video0")) << "not a camera\n";
  expect_failure(run("run --input v4l2:" + path("video0")), path("video0") + " is not a V4L2 capture device");
  expect_failure(run("run --input v4l2:/dev/null,"), "a device path is empty");
  expect_failure(run("run --input v4l2:/dev/null --camera-size 640"), "--camera-size '640'");
  const Outcome listed = run("cameras --dir " + dir_.string());
  EXPECT_EQ(listed.status, 0) << listed.output;
  EXPECT_NE(listed.output.find(path("video0") + ": not a V4L2 device"), std::string::npos) << listed.output;
  std::filesystem::remove(path("video0"));
  const Outcome none = run("cameras --dir " + dir_.string());
  EXPECT_NE(none.output.find("no camera found"), std::string::npos) << none.output;
}

// libcamera finds its cameras through the media controller: with no /dev/media* node
// there is none, and both a pair and a single camera give a clear error.
TEST_F(Cli, LibcameraInputWithoutACamera) {
  for (const auto& entry : std::filesystem::directory_iterator("/dev"))
    if (entry.path().filename().string().starts_with("media"))
      GTEST_SKIP() << entry.path() << " exists: this machine may have a libcamera camera";
  expect_failure(run("run --input libcamera:0,1"), "libcamera:0,1: no camera found");
  expect_failure(run("run --input libcamera:0"), "libcamera:0: no camera found");
  const Outcome listed = run("cameras --dir " + dir_.string());
  EXPECT_EQ(listed.status, 0) << listed.output;
  EXPECT_NE(listed.output.find("libcamera v0."), std::string::npos) << listed.output;
}

// The main job's first 30 frames, at full size and with its defaults (a drawn subject):
// measured 13.9 mm mean joint error, every frame's largest under 50 mm. Host only (a
// minute or more under ASan).
constexpr double kMainJobMeanMm = 20.0;
TEST_F(Cli, RunKeepsTheMainJobsHand) {
  const Outcome r = run("run --frames 30 --overlay " + path("o.png"));
  ASSERT_EQ(r.status, 0) << r.output;
  const std::size_t at = r.output.find("mean joint error ");
  ASSERT_NE(at, std::string::npos) << r.output;
  EXPECT_LT(std::stod(r.output.substr(at + 17)), kMainJobMeanMm) << r.output;
  EXPECT_NE(r.output.find("< 50 mm in 100 %"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("tracking left"), std::string::npos) << r.output;  // the scene's hand, found
}

// A board learns once per user and scene; a corrupt saved profile is reported and learnt anew.
TEST_F(Cli, RunSavesLoadsAndReplacesACorruptProfile) {
  const std::string model =
      " --profile " + path("profile.bin") +
      " --frames 1 --training-frames 5 --width 320 --height 240 --fx 411.4 --fy 411.4 --overlay " + path("o.png");
  const Outcome first = run("run" + model);
  ASSERT_EQ(first.status, 0) << first.output;
  EXPECT_NE(first.output.find("profile saved"), std::string::npos) << first.output;
  const std::size_t hand = first.output.find("hand: size ");
  ASSERT_NE(hand, std::string::npos) << first.output;
  const std::string learnt = first.output.substr(hand, first.output.find('\n', hand) - hand);
  const Outcome second = run("run" + model);
  ASSERT_EQ(second.status, 0) << second.output;
  EXPECT_NE(second.output.find("profile loaded"), std::string::npos) << second.output;
  EXPECT_EQ(second.output.find("training the skin model"), std::string::npos) << second.output;
  EXPECT_NE(second.output.find(learnt), std::string::npos) << "learnt: " << learnt << "\n" << second.output;
  std::string bytes = slurp(path("profile.bin"));
  bytes[bytes.size() / 2] ^= 0x5a;
  std::ofstream(path("profile.bin"), std::ios::binary) << bytes;
  const Outcome third = run("run" + model);
  ASSERT_EQ(third.status, 0) << third.output;
  EXPECT_NE(third.output.find("checksum"), std::string::npos) << third.output;
  EXPECT_NE(third.output.find("training a new one now"), std::string::npos) << third.output;
  EXPECT_NE(third.output.find("training the skin model"), std::string::npos) << third.output;
}

// `train` learns the profile alone and saves it; the next run loads it.
TEST_F(Cli, TrainSavesAProfileThatTheNextRunLoads) {
  const std::string small = " --training-frames 5 --width 320 --height 240 --fx 411.4 --fy 411.4";
  const Outcome trained = run("train" + small + " --profile " + path("p.bin"));
  ASSERT_EQ(trained.status, 0) << trained.output;
  EXPECT_NE(trained.output.find("profile saved to " + path("p.bin")), std::string::npos) << trained.output;
  EXPECT_EQ(trained.output.find(" frames, "), std::string::npos) << "no tracking: " << trained.output;
  const Outcome ran = run("run --frames 1" + small + " --overlay '' --profile " + path("p.bin"));
  ASSERT_EQ(ran.status, 0) << ran.output;
  EXPECT_NE(ran.output.find("profile loaded from"), std::string::npos) << ran.output;
  EXPECT_EQ(ran.output.find("training the skin model"), std::string::npos) << ran.output;
  expect_failure(run("train" + small), "no --profile");
}

// The host's end of the commands: only links that carry bytes back, clear errors.
TEST_F(Cli, CommandNamesWhatItCannotSendTo) {
  expect_failure(run("command train --link file:" + path("x")), "carries nothing back");
  expect_failure(run("command train --link stdout"), "carries nothing back");
  expect_failure(run("command train --link udp:127.0.0.1:5005"), "udp:PORT");
  expect_failure(run("command dance --link udp:5005"), "dance");
  expect_failure(run("command train --link udp:99999"), "UDP port '99999'");
  expect_failure(run("command status --link udp:" + free_udp_port() + " --seconds 0.2"), "no device sent anything");
}

// The pose link end to end: run writes it (to a file, standard output, UDP on loopback),
// listen decodes it, send plays a recording back through the device's writer.
const std::string kSmallRun = " --frames 3 --training-frames 5 --width 320 --height 240 --fx 411.4 --fy 411.4";

int count(const std::string& text, const std::string& needle) {
  int n = 0;
  for (std::size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

// listen's output without the receiver's clock.
std::string without_time(const std::string& json_lines) {
  std::string out;
  std::istringstream in(json_lines);
  for (std::string line; std::getline(in, line);)
    if (line.starts_with("{\"time\":")) out += line.substr(line.find(',')) + "\n";
  return out;
}

TEST_F(Cli, RunWritesThePoseLinkAndListenDecodesIt) {
  const Outcome r = run("run" + kSmallRun + " --overlay " + path("o.png") + " --link file:" + path("poses.bin"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("link file " + path("poses.bin") + ": 0 dropped, 0 failures"), std::string::npos) << r.output;
  const Outcome heard = run("listen " + path("poses.bin"));
  ASSERT_EQ(heard.status, 0) << heard.output;
  EXPECT_EQ(count(heard.output, "\"type\":\"hand\""), 3) << heard.output;
  EXPECT_GE(count(heard.output, "\"type\":\"hello\""), 1) << heard.output;
  EXPECT_NE(heard.output.find("\"frames_out\":3,"), std::string::npos) << heard.output;  // the last status
  EXPECT_NE(heard.output.find("\"board\":\""), std::string::npos) << heard.output;
  EXPECT_NE(heard.output.find(", 0 CRC errors, 0 malformed, 0 skipped, 0 missing"), std::string::npos) << heard.output;

  // Played back through the writer, the same messages.
  const Outcome sent = run("send " + path("poses.bin") + " --link file:" + path("again.bin"));
  ASSERT_EQ(sent.status, 0) << sent.output;
  const Outcome again = run("listen " + path("again.bin"));
  EXPECT_EQ(without_time(again.output), without_time(heard.output));

  // A damaged byte costs its frame and no other.
  std::string bytes = slurp(path("poses.bin"));
  bytes[bytes.size() / 2] ^= 0x20;
  std::ofstream(path("damaged.bin"), std::ios::binary) << bytes;
  const Outcome damaged = run("listen " + path("damaged.bin"));
  ASSERT_EQ(damaged.status, 0) << damaged.output;
  EXPECT_EQ(count(damaged.output, "{\"time\""), count(heard.output, "{\"time\"") - 1) << damaged.output;
  EXPECT_EQ(count(damaged.output, "\"gap\":1,"), 1) << damaged.output;

  expect_failure(run("listen " + path("nowhere.bin")), "nowhere.bin");
  expect_failure(run("send " + path("o.png") + " --link stdout"), "damaged frames");
  expect_failure(run("run --link bogus:x"), "unknown kind 'bogus'");
  expect_failure(run("run --link serial:/dev/ttyS0,fast"), "baud rate 'fast'");
  expect_failure(run("listen udp:99999"), "UDP port '99999'");
}

TEST_F(Cli, RunSendsPosesOnStandardOutputAndOverUdp) {
  const Outcome piped = run("run" + kSmallRun + " --overlay " + path("o.png") + " --link stdout 2>" +
                            path("status.txt") + " | " + kBin + " listen -");
  ASSERT_EQ(piped.status, 0) << piped.output;
  EXPECT_EQ(count(piped.output, "\"type\":\"hand\""), 3) << piped.output;
  EXPECT_NE(slurp(path("status.txt")).find("3 frames,"), std::string::npos);  // the status line moved aside

  // A free loopback port, then the receiver on it before the sender starts.
  const std::string port = free_udp_port();
  ASSERT_NE(port, "0");
  // The sender starts once listen says its port is open (within 30 s); listen stops half a
  // second after it (the training phase sends statuses once a second: how many varies).
  const std::string ready = path("listen.err");
  const Outcome udp =
      run(kBin + " listen udp:" + port + " --seconds 120 > " + path("heard.jsonl") + " 2> " + ready +
              " & heard=$!; for i in $(seq 300); do grep -q open " + ready + " && break; sleep 0.1; done; " + kBin +
              " run" + kSmallRun + " --overlay " + path("o.png") + " --link udp:127.0.0.1:" + port +
              "; rc=$?; sleep 0.5; kill $heard; wait; exit $rc",
          true);
  ASSERT_EQ(udp.status, 0) << udp.output;
  const std::string heard = slurp(path("heard.jsonl"));
  EXPECT_EQ(count(heard, "\"type\":\"hand\""), 3) << heard;
  EXPECT_NE(heard.find("\"frames_out\":3,"), std::string::npos) << heard;  // the last status
  // The training phase, then its end, said before the first hand.
  EXPECT_LT(heard.find("\"profile\":\"training\""), heard.find("\"profile\":\"ready\"")) << heard;
  EXPECT_LT(heard.find("\"profile\":\"ready\""), heard.find("\"type\":\"hand\"")) << heard;
}

}  // namespace

namespace {

// Emulated cameras: the scene and the training phase's waving hand through the capture
// path, the faults counted; each pose's latency to the link reported. At 10 frames/s the
// small frames leave the queue of buffers empty: every fault is read.
TEST_F(Cli, RunOnEmulatedCameras) {
  const Outcome r =
      run("run --input emulated:paired,loop=4,corrupt@5,step@8 --camera-fps 10 --frames 20 --training-frames 5"
          " --width 320 --height 240 --fx 411.4 --fy 411.4 --overlay " +
          path("o.png") + " --link file:" + path("poses.bin"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("through emulated cameras"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("buffer 5 flagged as bad by the driver"), std::string::npos) << r.output;
  // The step's frame dropped by the right camera; unpaired, its left partner and the
  // corrupt left frame's right one.
  EXPECT_NE(r.output.find("dropped 1 by the camera, 2 unpaired; 1 corrupt, lost 0 times"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("link latency, capture to the last byte handed to the link: first p50"), std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("mean joint error"), std::string::npos) << "no ground truth: " << r.output;
  const Outcome heard = run("listen " + path("poses.bin"));
  EXPECT_EQ(count(heard.output, "\"type\":\"hand\""), 20) << heard.output;
  expect_failure(run("run --input emulated:sideways"), "the layout is side-by-side or paired");
  expect_failure(run("run --input emulated:side-by-side,lost@3"), "a loss needs its length in seconds");
  expect_failure(run("run --input emulated:paired --calibration x.yml"), "its frames are rectified already");
}

// A calibration file's typo is reported, naming the file, before any camera is opened.
TEST_F(Cli, CameraCalibrationIsCheckedFirst) {
  std::ofstream(path("calib.yml"))
      << "%YAML:1.0\nK1: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 1, 0 ]\n";
  expect_failure(run("run --input v4l2:/dev/video99 --calibration " + path("calib.yml")), "calib.yml");
  expect_failure(run("run --input v4l2:/dev/video99 --calibration " + path("missing.yml")), "missing.yml");
}

}  // namespace

namespace {

using Clock = std::chrono::steady_clock;

// `stereohand run` as systemd starts a Type=notify service with a watchdog: NOTIFY_SOCKET,
// WATCHDOG_USEC and WATCHDOG_PID (its own) set; its output to a file.
class ServiceRun {
 public:
  ServiceRun(const std::string& args, const std::string& socket, const std::string& output) {
    const std::string line = "NOTIFY_SOCKET=" + socket + " WATCHDOG_USEC=200000 WATCHDOG_PID=$$ exec " + kBin + " " +
                             args + " > " + output + " 2>&1";
    pid_ = ::fork();
    if (pid_ == 0) {
      ::execl("/bin/sh", "sh", "-c", line.c_str(), nullptr);
      ::_exit(127);
    }
  }
  ~ServiceRun() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
  }
  void signal(int s) const { ::kill(pid_, s); }
  // True once it handles `s` (SigCgt in /proc/PID/status): its handlers are in place.
  bool catches(int s) const {
    std::ifstream status("/proc/" + std::to_string(pid_) + "/status");
    for (std::string line; std::getline(status, line);)
      if (line.starts_with("SigCgt:")) return std::stoull(line.substr(7), nullptr, 16) >> (s - 1) & 1;
    return false;
  }
  // Its exit status within `timeout`: -1 when a signal killed it, -2 when it still runs.
  int wait(std::chrono::seconds timeout) {
    const auto end = Clock::now() + timeout;
    int status = 0;
    while (::waitpid(pid_, &status, WNOHANG) == 0) {
      if (Clock::now() >= end) return -2;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

 private:
  pid_t pid_ = -1;
};

// Messages, each added to `heard`, until one holds `needle` (true) or `seconds` pass.
bool hear(sh::test::NotifySocket& socket, const std::string& needle, int seconds, std::string& heard) {
  const auto end = Clock::now() + std::chrono::seconds(seconds);
  while (Clock::now() < end) {
    const std::string m = socket.receive();
    heard += m + "\n--\n";
    if (m.find(needle) != std::string::npos) return true;
  }
  return false;
}

// SIGTERM ends the job with status 0 within a second (3 s: room for a loaded machine).
// Returns its output.
std::string stop_cleanly(ServiceRun& job, const std::string& output) {
  const auto t0 = Clock::now();
  job.signal(SIGTERM);
  const int status = job.wait(std::chrono::seconds(60));
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  const std::string out = slurp(output);
  EXPECT_EQ(status, 0) << out;
  EXPECT_LT(seconds, 3.0) << out;
  return out;
}

// Long enough that only a signal ends it; small frames keep it quick.
const std::string kServiceRun =
    "run --frames 100000 --training-frames 5 --width 320 --height 240 --fx 411.4 --fy 411.4";

// The number of frames in the summary line ("N frames, R frames/s ...").
std::string summary_frames(const std::string& output) {
  const std::size_t at = output.rfind(" frames, ");
  if (at == std::string::npos) return "none";
  const std::size_t line = output.rfind('\n', at);
  return output.substr(line + 1, at - line - 1);
}

// The loop is running when the watchdog hears from it; SIGTERM lands in a frame (they take
// most of its time), that frame ends, the link is flushed and the job exits 0.
TEST_F(Cli, RunTellsSystemdItIsReadyAndAliveAndStopsCleanlyOnSigterm) {
  sh::test::NotifySocket socket("stereohand-cli-notify");
  ServiceRun job(kServiceRun + " --overlay " + path("o.png") + " --link file:" + path("poses.bin"), socket.path(),
                 path("out.txt"));
  std::string heard;
  ASSERT_TRUE(hear(socket, "READY=1", 120, heard)) << heard << slurp(path("out.txt"));
  ASSERT_TRUE(hear(socket, "WATCHDOG=1", 10, heard)) << heard;
  EXPECT_NE(heard.find("\nSTATUS="), std::string::npos) << heard;
  EXPECT_NE(heard.find(" fps, "), std::string::npos) << heard;
  const std::string out = stop_cleanly(job, path("out.txt"));
  EXPECT_TRUE(hear(socket, "STOPPING=1", 5, heard)) << heard;
  const std::string frames = summary_frames(out);
  const Outcome link = run("listen " + path("poses.bin"));
  const std::size_t last_status = link.output.rfind("\"frames_out\":");
  ASSERT_NE(last_status, std::string::npos) << link.output;
  const std::string flushed = "\"frames_out\":" + frames + ",";  // the last status: every frame's pose went out
  EXPECT_EQ(link.output.substr(last_status, flushed.size()), flushed) << out;
  expect_failure(run("run --frames 0"), "--frames must be at least 1");  // no end: camera input only
}

// A signal in the training phase ends it at the next frame: exit 0, nothing saved. Long
// training (without the signal it takes several seconds) at a quarter of the size.
TEST_F(Cli, RunStopsInTheTrainingPhaseWithoutSavingTheProfile) {
  sh::test::NotifySocket socket("stereohand-cli-training");
  ServiceRun job("run --training-frames 300 --width 160 --height 120 --fx 205.7 --fy 205.7 --profile " +
                     path("profile.bin") + " --overlay " + path("o.png"),
                 socket.path(), path("out.txt"));
  const auto end = Clock::now() + std::chrono::seconds(60);
  while (!job.catches(SIGTERM) && Clock::now() < end) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  const std::string out = stop_cleanly(job, path("out.txt"));
  EXPECT_FALSE(std::filesystem::exists(path("profile.bin"))) << out;
}

// SIGUSR1 runs the training phase again on the input and saves its profile; the link's
// train command (over UDP, answered from the port the device sends to) does the same.
TEST_F(Cli, RunTrainsAgainOnSigusr1AndOnTheLinksTrainCommand) {
  const std::string port = free_udp_port();
  ASSERT_NE(port, "0");
  sh::test::NotifySocket socket("stereohand-cli-train");
  ServiceRun job(kServiceRun + " --overlay '' --profile " + path("p.bin") + " --link udp:127.0.0.1:" + port,
                 socket.path(), path("out.txt"));
  std::string heard;
  ASSERT_TRUE(hear(socket, "READY=1", 120, heard)) << heard << slurp(path("out.txt"));
  std::filesystem::remove(path("p.bin"));
  job.signal(SIGUSR1);
  ASSERT_TRUE(hear(socket, "RELOADING=1", 10, heard)) << heard;
  ASSERT_TRUE(hear(socket, "READY=1", 60, heard)) << heard << slurp(path("out.txt"));
  EXPECT_TRUE(std::filesystem::exists(path("p.bin"))) << slurp(path("out.txt"));
  const Outcome sent = run("command train --link udp:" + port + " --seconds 30");
  ASSERT_EQ(sent.status, 0) << sent.output;
  EXPECT_NE(sent.output.find("command: train sent to 127.0.0.1:"), std::string::npos) << sent.output;
  ASSERT_TRUE(hear(socket, "RELOADING=1", 10, heard)) << heard;
  ASSERT_TRUE(hear(socket, "READY=1", 60, heard)) << heard << slurp(path("out.txt"));
  const std::string out = stop_cleanly(job, path("out.txt"));
  EXPECT_EQ(count(out, "training asked for"), 2) << out;
  EXPECT_EQ(count(out, "training the skin model"), 3) << out;
  EXPECT_NE(out.find("link commands: 1 taken, 0 refused"), std::string::npos) << out;
}

// SIGHUP ends the loop and starts the job again: the options read again, the input
// reopened, the profile learnt at the first start kept.
TEST_F(Cli, RunStartsAgainOnSighupWithItsProfile) {
  sh::test::NotifySocket socket("stereohand-cli-reload");
  ServiceRun job(kServiceRun + " --overlay " + path("o.png"), socket.path(), path("out.txt"));
  std::string heard;
  ASSERT_TRUE(hear(socket, "READY=1", 120, heard)) << heard << slurp(path("out.txt"));
  job.signal(SIGHUP);
  ASSERT_TRUE(hear(socket, "RELOADING=1", 10, heard)) << heard;
  ASSERT_TRUE(hear(socket, "READY=1", 60, heard)) << heard << slurp(path("out.txt"));
  const std::string out = stop_cleanly(job, path("out.txt"));
  EXPECT_EQ(count(out, "training the skin model"), 1) << out;
  EXPECT_NE(out.find("SIGHUP: starting again"), std::string::npos) << out;
  EXPECT_NE(out.find("profile kept from the last start"), std::string::npos) << out;
}

}  // namespace
