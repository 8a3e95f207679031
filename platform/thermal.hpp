#pragma once
#include <optional>
#include <string>

namespace sh::platform {

// The CPU's temperature from the kernel's thermal zones (/sys/class/thermal): the first
// zone whose type names the CPU or SoC, else the first zone. Boards without one read nothing.
class Thermometer {
 public:
  explicit Thermometer(const std::string& root = "/sys/class/thermal");
  std::optional<float> celsius() const;  // no allocation

 private:
  std::string path_;  // empty: none
};

}  // namespace sh::platform
