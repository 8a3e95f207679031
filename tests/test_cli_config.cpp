// `run --config` and `run --print-config` through the binary: the file over the board's
// defaults, the options given over the file, and every error named before a device is.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cli_helpers.hpp"

using namespace sh_cli_test;

namespace {

// The printed configuration without its comment lines.
std::string keys_of(const std::string& printed) {
  std::istringstream in(printed);
  std::string keys;
  for (std::string line; std::getline(in, line);)
    if (!line.starts_with("#")) keys += line + "\n";
  return keys;
}

bool has(const std::string& text, const std::string& needle) {
  return text.find(needle) != std::string::npos;
}

const std::string kSmallScene = " --width 320 --height 240 --fx 411.4 --fy 411.4";

TEST_F(Cli, RunTakesItsSettingsFromTheFileAndTheOptionsGivenOverThem) {
  std::ofstream(path("run.toml")) << "[input]\nframes = 3\ntraining_frames = 5\n[output]\noverlay = \"" << path("o.png")
                                  << "\"\n[link]\ntransport = \"file\"\npath = \"" << path("poses.bin") << "\"\n";
  const Outcome r = run("run --config " + path("run.toml") + kSmallScene);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(has(r.output, "\n3 frames,")) << r.output;
  EXPECT_TRUE(has(r.output, "link file " + path("poses.bin") + ": 0 dropped")) << r.output;
  EXPECT_TRUE(std::filesystem::exists(path("o.png")));
  std::filesystem::remove(path("o.png"));

  const Outcome over = run("run --config " + path("run.toml") + kSmallScene + " --frames 2 --overlay ''");
  ASSERT_EQ(over.status, 0) << over.output;
  EXPECT_TRUE(has(over.output, "\n2 frames,")) << over.output;
  EXPECT_FALSE(has(over.output, "overlay of frame")) << over.output;  // "": none
  EXPECT_FALSE(std::filesystem::exists(path("o.png")));
}

TEST_F(Cli, RunPrintsTheMergedConfigurationAndReadsItBack) {
  std::ofstream(path("a.toml")) << "[stereo]\nthreads = 3\nmethod = \"traditional\"\n[link]\nbaud = 9600\n";
  // Devices that are not there: printing touches none.
  const Outcome printed = run("run --config " + path("a.toml") +
                              " --threads 4 --link udp:127.0.0.1:9 --input v4l2:/dev/video98,/dev/video99 "
                              "--camera-size 640x480 --cpus 2,3 --worker-cpus 3,2 --mlock --print-config");
  ASSERT_EQ(printed.status, 0) << printed.output;
  for (const char* line :
       {"\nthreads = 4\n", "\nmethod = \"traditional\"\n", "\nbaud = 9600\n", "\ntransport = \"udp\"\n", "\nport = 9\n",
        "\nsource = \"v4l2\"\n", "\ndevices = [\"/dev/video98\", \"/dev/video99\"]\n", "\nwidth = 640\nheight = 480\n",
        "\nlock_memory = true\ncpus = [2, 3]\nworker_cpus = [3, 2]\n", "\nmemory_limit_mib = 1024"})
    EXPECT_TRUE(has(printed.output, line)) << "lacks " << line << ":\n" << printed.output;
  EXPECT_TRUE(has(printed.output, "< " + path("a.toml") + " <")) << printed.output;

  std::ofstream(path("printed.toml")) << printed.output;
  const Outcome again = run("run --config " + path("printed.toml") + " --print-config");
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_EQ(keys_of(again.output), keys_of(printed.output));
}

// The installed file is the compiled-in defaults.
TEST_F(Cli, TheBuildsConfigurationFileIsTheCompiledInDefaults) {
  if (std::filesystem::exists("/etc/stereohand/stereohand.toml"))
    GTEST_SKIP() << "/etc/stereohand/stereohand.toml exists: run reads it";
  const std::string built = (std::filesystem::path(kBin).parent_path() / "stereohand.toml").string();
  const Outcome defaults = run("run --print-config");
  ASSERT_EQ(defaults.status, 0) << defaults.output;
  EXPECT_TRUE(has(defaults.output, "< no configuration file <")) << defaults.output;
  const Outcome file = run("run --print-config --config " + built);
  ASSERT_EQ(file.status, 0) << file.output;
  EXPECT_EQ(keys_of(file.output), keys_of(defaults.output));
}

// A camera that touched would say "not a V4L2 device"; each error is the configuration's.
TEST_F(Cli, RunNamesEveryConfigurationErrorBeforeTouchingADevice) {
  const std::string camera = "[input]\nsource = \"v4l2\"\n[camera]\ndevices = [\"/dev/null\"]\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {camera + "thread = 2\n", ":5:1: camera.thread: unknown key"},
      {camera + "fps = \"fast\"\n", ":5:7: camera.fps: expected a number, got a string"},
      {camera + "width = -1\nheight = 480\n", ":5:9: camera.width: -1 is out of range [0, 16384]"},
      {camera + "format = \"h264\"\n", ":5:10: camera.format: unknown format 'h264'"},
      {
          camera + "fps = \n",
          ":5:",
      },
      {camera + "calibration = \"" + path("missing.yml") + "\"\n", ":5:15: camera.calibration: '"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const std::string file = path(("bad" + std::to_string(i) + ".toml").c_str());
    std::ofstream(file) << cases[i].first;
    const Outcome r = run("run --config " + file);
    expect_failure(r, file + cases[i].second);
    EXPECT_FALSE(has(r.output, "V4L2")) << r.output;
  }
  expect_failure(run("run --config " + path("none.toml")), path("none.toml") + ": cannot read the configuration file");
  std::ofstream(path("camera.toml")) << camera;
  expect_failure(run("run --config " + path("camera.toml") + " --threads 0"),
                 "command line --threads: stereo.threads: 0 is out of range [1, 64]");
  expect_failure(run("run --config " + path("camera.toml") + " --camera-size 640x"), "--camera-size '640x'");
  expect_failure(run("run --config " + path("camera.toml") + " --print-config --link udp:host"),
                 "--link 'udp:host': expected udp:HOST:PORT");
}

}  // namespace
