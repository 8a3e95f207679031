#pragma once
// The binaries run as a user runs them: exit status and output (stdout and stderr), and
// a scratch folder per test (the Cli fixture).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace sh_cli_test {

inline const std::string kBin = STEREOHAND_BINARY;
inline const std::string kLab = STEREOHAND_LAB_BINARY;  // empty where the lab tools are not built
inline const std::string kData = STEREOHAND_DATA_DIR;

struct Outcome {
  int status;
  std::string output;
};

inline Outcome run_binary(const std::string& binary, const std::string& args) {
  const std::string cmd = binary + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  Outcome r{-1, ""};
  if (!p) return r;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) r.output += buf;
  const int s = pclose(p);
  r.status = WIFEXITED(s) ? WEXITSTATUS(s) : -1;
  return r;
}

// stereohand, the product, and stereohand-lab, the research tools; or a shell line.
inline Outcome run(const std::string& args, bool shell_line = false) {
  return shell_line ? run_binary("", "(" + args + ")") : run_binary(kBin, args);
}
inline Outcome lab(const std::string& args) {
  return run_binary(kLab, args);
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("stereohand-cli-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string path(const char* name) const { return (dir_ / name).string(); }
  std::filesystem::path dir_;
};

inline void expect_failure(const Outcome& r, const std::string& needle) {
  EXPECT_NE(r.status, 0) << r.output;
  EXPECT_NE(r.status, -1) << "crashed: " << r.output;
  EXPECT_NE(r.output.find(needle), std::string::npos) << "message lacks '" << needle << "': " << r.output;
}

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

}  // namespace sh_cli_test
