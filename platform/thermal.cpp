#include "platform/thermal.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>

namespace sh::platform {
namespace {

bool names_cpu(const std::string& type) {
  for (const char* word : {"cpu", "CPU", "soc", "SOC", "x86_pkg"})
    if (type.find(word) != std::string::npos) return true;
  return false;
}

}  // namespace

Thermometer::Thermometer(const std::string& root) {
  for (int zone = 0; zone < 16; ++zone) {
    const std::string dir = root + "/thermal_zone" + std::to_string(zone);
    std::ifstream type_file(dir + "/type");
    std::string type;
    if (!std::getline(type_file, type)) break;
    if (path_.empty() || names_cpu(type)) path_ = dir + "/temp";
    if (names_cpu(type)) break;
  }
}

std::optional<float> Thermometer::celsius() const {
  if (path_.empty()) return std::nullopt;
  const int fd = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return std::nullopt;
  char text[32];
  const ssize_t n = ::read(fd, text, sizeof text - 1);
  ::close(fd);
  if (n <= 0) return std::nullopt;
  text[n] = 0;
  char* end = nullptr;
  const long millidegrees = std::strtol(text, &end, 10);
  if (end == text) return std::nullopt;
  return static_cast<float>(millidegrees) / 1000.f;
}

}  // namespace sh::platform
