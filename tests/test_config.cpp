// The configuration: the board's defaults, files over them, every error naming where the
// bad value is and which key, and the printed configuration reading back to itself.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "config/config.hpp"
#include "expect_error.hpp"
#include "stereo/constrained_stereo.hpp"
#include "stereo/semi_global.hpp"

namespace {

namespace fs = std::filesystem;
using sh::config::Configured;

const fs::path kBoardFiles = STEREOHAND_BOARD_TOMLS;

// The defaults with `text` (from "test.toml") over them, validated.
Configured configured(const std::string& text) {
  Configured c = sh::config::compiled_defaults();
  sh::config::apply_toml(text, "test.toml", c);
  sh::config::validate(c);
  return c;
}

// Each `text` fails naming every one of its needles.
struct BadText {
  std::string text;
  std::vector<std::string> needles;
};

void expect_errors(const std::vector<BadText>& cases) {
  for (const BadText& bad : cases) {
    SCOPED_TRACE(bad.text);
    try {
      configured(bad.text);
      ADD_FAILURE() << "no error";
    } catch (const sh::Error& e) {
      for (const std::string& needle : bad.needles)
        EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what() << "\nlacks: " << needle;
    }
  }
}

std::vector<std::string> every_key() {
  std::vector<std::string> keys;
  for (const auto& [key, origin] : sh::config::compiled_defaults().origins) keys.push_back(key);
  return keys;
}

TEST(Config, CompiledInDefaultsSetEveryKeyAndValidate) {
  const Configured c = sh::config::compiled_defaults();
  EXPECT_EQ(c.origins.size(), 39u);
  for (const auto& [key, origin] : c.origins)
    EXPECT_EQ(origin.rfind("compiled-in defaults (board " + std::string(sh::config::board_name()) + "):", 0), 0u)
        << key << ": " << origin;
  EXPECT_NO_THROW(sh::config::validate(c));
}

// One source for the run's defaults: the template holds the libraries' own.
TEST(Config, DefaultsAreTheStagesOwn) {
  const sh::config::Config c = sh::config::compiled_defaults().config;
  const sh::ConstrainedConfig pulls;
  EXPECT_EQ(static_cast<float>(c.stereo.alpha), pulls.alpha);
  EXPECT_EQ(static_cast<float>(c.stereo.beta), pulls.beta);
  EXPECT_EQ(static_cast<float>(c.stereo.hold), pulls.hold);
  EXPECT_EQ(static_cast<float>(c.stereo.min_support), pulls.min_support);
  EXPECT_EQ(c.stereo.edge_step, sh::SemiGlobalConfig{}.edge_step);
}

// Each board's file, as the build installs it, sets every key by itself and validates.
TEST(Config, EveryBoardsFileSetsEveryKeyAndValidates) {
  std::vector<std::string> boards;
  for (const auto& entry : fs::directory_iterator(kBoardFiles)) {
    const std::string file = entry.path().string();
    SCOPED_TRACE(file);
    Configured c;
    sh::config::apply_file(file, c);
    EXPECT_EQ(c.origins.size(), every_key().size());
    EXPECT_NO_THROW(sh::config::validate(c));
    const std::string board = entry.path().stem().string();
    boards.push_back(board);
    EXPECT_EQ(c.config.input.source == "synth", board == "host-emulated") << c.config.input.source;
    EXPECT_GE(c.config.system.memory_limit_mib, 1024) << "every board has a limit, at least half of 2 GiB";
    if (board == "rk3588") {
      EXPECT_EQ(c.config.system.worker_cpus, (std::vector<std::int64_t>{4, 5, 6, 7}));
    }
  }
  for (const char* board : {"rpi5", "rpi4", "jetson-orin", "rk3588", "generic-uvc", "host-emulated", "template"})
    EXPECT_NE(std::find(boards.begin(), boards.end(), board), boards.end()) << board;
}

TEST(Config, AFileSetsOnlyTheKeysItGives) {
  const Configured defaults = sh::config::compiled_defaults();
  const Configured c = configured("# a comment\n[stereo]\nthreads = 3\n\n[camera]\nfps = 25\n");
  EXPECT_EQ(c.config.stereo.threads, 3);
  EXPECT_EQ(c.origins.at("stereo.threads"), "test.toml:3:11");
  EXPECT_EQ(c.config.camera.fps, 25.0);  // an integer is a number
  sh::config::Config expected = defaults.config;
  expected.stereo.threads = 3;
  expected.camera.fps = 25;
  EXPECT_EQ(c.config, expected);
  EXPECT_EQ(c.origins.at("stereo.method"), defaults.origins.at("stereo.method"));
}

TEST(Config, DottedKeysAndInlineTablesAreTheSameKeys) {
  EXPECT_EQ(configured("stereo.threads = 3\n").config.stereo.threads, 3);
  EXPECT_EQ(configured("link = { transport = \"udp\", host = \"h\", port = 9 }\n").config.link.port, 9);
}

TEST(Config, UnknownKeysAndSectionsAreNamedWithTheirLineAndTheNearestKey) {
  expect_errors({
      {"[stereo]\nthread = 3\n", {"test.toml:2:1: stereo.thread: unknown key (did you mean 'stereo.threads'?)"}},
      {"[camera]\nthreads = 3\n", {"test.toml:2:1: camera.threads: unknown key", "'stereo.threads'"}},
      {"threads = 3\n", {"test.toml:1:1: threads: unknown key", "'stereo.threads'"}},
      {"[stero]\nthreads = 3\n", {"test.toml:1:2: stero: unknown section (did you mean 'stereo'?)"}},
      {"[link]\nspeed = 3\n", {"test.toml:2:1: link.speed: unknown key"}},
      {"[stereo.extra]\nx = 1\n", {"stereo.extra: unknown key"}},
  });
  try {
    configured("[zzzzzz]\n");
    ADD_FAILURE() << "no error";
  } catch (const sh::Error& e) {
    EXPECT_EQ(std::string(e.what()).find("did you mean"), std::string::npos) << e.what();  // nothing near
  }
}

TEST(Config, WrongTypesAreNamed) {
  expect_errors({
      {"[stereo]\nthreads = \"4\"\n", {"test.toml:2:11: stereo.threads: expected an integer, got a string"}},
      {"[stereo]\nthreads = 4.0\n", {"stereo.threads: expected an integer, got a floating-point number"}},
      {"[camera]\nfps = \"30\"\n", {"test.toml:2:7: camera.fps: expected a number, got a string"}},
      {"[camera]\nformat = 1\n", {"camera.format: expected a string, got an integer"}},
      {"[camera]\ndevices = \"/dev/video0\"\n", {"camera.devices: expected an array of strings, got a string"}},
      {"[camera]\ndevices = [\"/dev/video0\", 2]\n", {"test.toml:2:27: camera.devices[1]: expected a string"}},
      {"[link]\nrtscts = 1\n", {"link.rtscts: expected true or false, got an integer"}},
      {"[system]\ncpus = 2\n", {"system.cpus: expected an array of integers, got an integer"}},
      {"[system]\ncpus = [2, \"3\"]\n", {"test.toml:2:12: system.cpus[1]: expected an integer, got a string"}},
      {"[system]\nworker_cpus = 4\n",
       {"test.toml:2:15: system.worker_cpus: expected an array of integers, got an integer"}},
      {"[system]\nworker_cpus = [4, 5.0]\n",
       {"test.toml:2:19: system.worker_cpus[1]: expected an integer, got a floating-point number"}},
      {"[link]\nbaud = 1979-05-27\n", {"link.baud: expected an integer, got a date or time"}},
      {"stereo = 3\n", {"test.toml:1:10: stereo: expected a table ([stereo]), got an integer"}},
      {"[[stereo]]\nthreads = 3\n", {"stereo: expected a table ([stereo]), got an array"}},
  });
}

TEST(Config, OutOfRangeValuesAreNamed) {
  expect_errors({
      {"[stereo]\nthreads = 0\n", {"test.toml:2:11: stereo.threads: 0 is out of range [1, 64]"}},
      {"[stereo]\nthreads = 9223372036854775807\n", {"stereo.threads: 9223372036854775807 is out of range"}},
      {"[camera]\nfps = 0\n", {"test.toml:2:7: camera.fps: 0.0 is out of range (0.0, 1000.0]"}},
      {"[camera]\nfps = nan\n", {"camera.fps: nan is out of range"}},
      {"[camera]\nfps = inf\n", {"camera.fps: inf is out of range"}},
      {"[stereo]\nalpha = -0.5\n", {"stereo.alpha: -0.5 is out of range [0.0, 1000.0]"}},
      {"[link]\nport = 65536\n", {"link.port: 65536 is out of range [1, 65535]"}},
      {"[link]\nbaud = 49\n", {"link.baud: 49 is out of range [50, 16000000]"}},
      {"[synth]\nseed = -1\n", {"synth.seed: -1 is out of range"}},
      {"[system]\nrealtime_priority = 100\n", {"system.realtime_priority: 100 is out of range [0, 99]"}},
      {"[system]\ncpus = [0, 1024]\n", {"test.toml:2:8: system.cpus: 1024 is out of range [0, 1023]"}},
      {"[system]\nworker_cpus = [4, -1]\n", {"test.toml:2:15: system.worker_cpus: -1 is out of range [0, 1023]"}},
      {"[system]\nmemory_limit_mib = -1\n", {"system.memory_limit_mib: -1.0 is out of range [0.0, 1e+06]"}},
      {"[output]\noverlay_frame = -2\n", {"output.overlay_frame: -2 is out of range [-1, "}},
      {"[input]\ntraining_frames = 1\n", {"input.training_frames: 1 is out of range [2, "}},
      {"[camera]\ndevices = [\"a\", \"b\", \"c\"]\n",
       {"test.toml:2:11: camera.devices: at most 2 device paths, got 3"}},
      {"[camera]\ndevices = [\"\"]\n", {"camera.devices: a device path is empty"}},
      {"[camera]\ndevices = [\"a,b\"]\n", {"camera.devices: a device path cannot hold a comma"}},
      {"[tracking]\nprofile = \"a\\u0000b\"\n", {"tracking.profile: holds a NUL character"}},
  });
}

TEST(Config, UnknownChoicesAreNamed) {
  expect_errors({
      {"[input]\nsource = \"camera\"\n",
       {"test.toml:2:10: input.source: unknown source 'camera', expected one of synth, v4l2, libcamera, stb"}},
      {"[synth]\nbackground = \"B9\"\n", {"synth.background: unknown background 'B9'"}},
      {"[tracking]\ntracker = \"kalman\"\n",
       {"tracking.tracker: unknown tracker 'kalman', expected one of icppso, pso"}},
      {"[link]\ntransport = \"can\"\n", {"link.transport: unknown transport 'can'"}},
      {"[camera]\nformat = \"YUYV\"\n", {"camera.format: unknown format 'YUYV', expected one of yuyv, mjpeg"}},
  });
}

TEST(Config, KeysThatNeedOthersAreNamed) {
  expect_errors({
      {"[input]\nsource = \"v4l2\"\n", {"test.toml:2:10: input.source: 'v4l2' needs camera.devices"}},
      {"[input]\nsource = \"stb\"\n", {"input.source: 'stb' needs input.sequence"}},
      {"[camera]\nwidth = 640\n", {"test.toml:2:9: camera.width: camera.width and camera.height are both set"}},
      {"[link]\ntransport = \"serial\"\n", {"test.toml:2:13: link.transport: 'serial' needs link.device"}},
      {"[link]\ntransport = \"udp\"\n", {"link.transport: 'udp' needs link.host"}},
      {"[link]\ntransport = \"file\"\n", {"link.transport: 'file' needs link.path"}},
      {"[link]\ntransport = \"serial\"\ndevice = \"/dev/tty,x\"\n",
       {"test.toml:3:10: link.device: a serial port path cannot hold a comma"}},
  });
  EXPECT_NO_THROW(configured("[input]\nsource = \"v4l2\"\n[camera]\ndevices = [\"/dev/video0\", \"/dev/video2\"]\n"));
  EXPECT_NO_THROW(configured("[camera]\nwidth = 640\nheight = 480\n"));
}

TEST(Config, SyntaxErrorsAreNamedWithTheirLine) {
  expect_errors({
      {"[stereo\nthreads = 3\n", {"test.toml:1:8: TOML syntax error"}},
      {"[stereo]\nthreads = 3\nthreads = 4\n", {"test.toml:3:", "TOML syntax error", "'threads'"}},
      {"[stereo]\nthreads =\n", {"test.toml:2:", "TOML syntax error"}},
      {"[tracking]\nprofile = \"\xff\"\n", {"test.toml:2:", "TOML syntax error"}},
  });
}

// Outside strings and comments toml++ 3.3 would misread them (undefined behaviour).
TEST(Config, NonAsciiCharactersAreRefusedWhereTomlAllowsNone) {
  expect_errors({
      {"[st\xc3\xa9reo]\n", {"test.toml:1:4: a non-ASCII character outside a string or comment"}},
      {"[stereo]\nthreads = 3\xc2\xa7\n", {"test.toml:2:12: a non-ASCII character"}},
      {"[tracking]\nprofile = \"\"\"\\\n  \xc2\xa7\"\"\"\n", {"test.toml:3:3: a non-ASCII character", "\\uXXXX"}},
      {"[tracking]\nprofile = \"\"\"a\"\"\"\"\"\xc2\xa7\n", {"test.toml:2:20: a non-ASCII character"}},
      {"[tracking]\nprofile = \"\\\xc2\xa7\"\n", {"test.toml:2:13: a non-ASCII character"}},
      {"[camera]\ndevices = [2\"\xd1\x80\"]\n", {"test.toml:2:13: TOML syntax error"}},  // no string: a number
      {"[tracking]\nprofile = \"a\"\"\xc2\xa7\"\n", {"test.toml:2:14: TOML syntax error"}},
  });
  const std::string home = "/home/jos\xc3\xa9/profile.bin";
  const Configured c =
      configured("\xEF\xBB\xBF# Kamera f\xc3\xbcr links\n[tracking]\nprofile = \"" + home +
                 "\"\n[output]\noverlay = '''\xc3\xa9\n'''\n[camera]\ncalibration = \"\"\"\\\n \\u00e9\"\"\"\n");
  EXPECT_EQ(c.config.tracking.profile, home);
  EXPECT_EQ(c.config.output.overlay, "\xc3\xa9\n");
  EXPECT_EQ(c.config.camera.calibration, "\xc3\xa9");
}

TEST(Config, FilesThatAreNoConfigurationAreNamed) {
  const fs::path dir = fs::temp_directory_path() / "stereohand-config-test";
  fs::create_directories(dir);
  Configured c;
  expect_error([&] { sh::config::apply_file((dir / "missing.toml").string(), c); },
               "missing.toml: cannot read the configuration file: No such file or directory");
  expect_error([&] { sh::config::apply_file(dir.string(), c); }, "stereohand-config-test: a folder");
  std::ofstream(dir / "large.toml") << std::string(64 * 1024, '#') << "\n";
  expect_error([&] { sh::config::apply_file((dir / "large.toml").string(), c); }, "large.toml: over 64 KiB");
  std::ofstream(dir / "bad.toml") << "[input]\nframes = -1\n";
  expect_error([&] { sh::config::apply_file((dir / "bad.toml").string(), c); },
               (dir / "bad.toml").string() + ":2:10: input.frames: -1 is out of range");
  fs::remove_all(dir);
}

TEST(Config, TheFileReadIsTheGivenOneElseTheDefaultWhereItExists) {
  const fs::path dir = fs::temp_directory_path() / "stereohand-config-choice";
  fs::create_directories(dir);
  const std::string fallback = (dir / "stereohand.toml").string();
  EXPECT_EQ(sh::config::file_to_read("", fallback), std::nullopt);
  std::ofstream(fallback) << "";
  EXPECT_EQ(sh::config::file_to_read("", fallback), fallback);
  EXPECT_EQ(sh::config::file_to_read("given.toml", fallback), "given.toml");
  EXPECT_EQ(sh::config::file_to_read("given.toml", "/nowhere/stereohand.toml"), "given.toml");
  fs::remove_all(dir);
  EXPECT_EQ(sh::config::default_file(), "/etc/stereohand/stereohand.toml");
}

TEST(Config, PrintedConfigurationReadsBackToTheSame) {
  Configured c = sh::config::compiled_defaults();
  sh::config::Config& k = c.config;
  k.input.source = "libcamera";
  k.camera.devices = {"/base/axi/pcie@120000/rp1/i2c@88000/imx219@10", "1"};
  k.camera.width = 1280;
  k.camera.height = 720;
  k.camera.fps = 29.97;
  k.camera.calibration = "C:\\cal \"quoted\" 'single' \t tab\nnewline é ü \x01\x7f";
  k.tracking.profile = "x\ny'''";  // toml++'s own printer gets this one wrong
  k.stereo.alpha = 0.1;
  k.stereo.min_support = 1e-7;
  k.synth.seed = INT64_MAX;
  k.link.rtscts = true;
  k.link.host = "::1";
  k.system.cpus = {2, 3};
  k.system.worker_cpus = {4, 5, 6, 7};
  k.system.memory_limit_mib = 96.5;
  const std::string printed = sh::config::to_toml(k);
  const Configured back = configured(printed);
  EXPECT_EQ(back.config, k) << printed;
  EXPECT_EQ(sh::config::to_toml(back.config), printed);
  EXPECT_NE(printed.find("alpha = 0.1\n"), std::string::npos) << printed;  // the shortest text
  EXPECT_NE(printed.find("[camera]\ndevices = ["), std::string::npos) << printed;
  const sh::config::Config defaults = sh::config::compiled_defaults().config;
  EXPECT_EQ(configured(sh::config::to_toml(defaults)).config, defaults);
}

TEST(Config, ACameraInputsCalibrationFilesMustExist) {
  const fs::path dir = fs::temp_directory_path() / "stereohand-config-calibration";
  fs::create_directories(dir);
  const std::string left = (dir / "left.yaml").string(), right = (dir / "right.yaml").string();
  std::ofstream(left) << "";
  const std::string camera = "[input]\nsource = \"v4l2\"\n[camera]\ndevices = [\"/dev/video0\"]\n";
  const Configured missing = configured(camera + "calibration = \"" + left + "," + right + "\"\n");
  expect_error([&] { sh::config::check_files_exist(missing); },
               "test.toml:5:15: camera.calibration: '" + right + "' does not exist");
  std::ofstream(right) << "";
  EXPECT_NO_THROW(sh::config::check_files_exist(missing));
  const Configured synth = configured("[camera]\ncalibration = \"/nowhere.yaml\"\n");
  EXPECT_NO_THROW(sh::config::check_files_exist(synth));  // not read without a camera
  fs::remove_all(dir);
}

}  // namespace
