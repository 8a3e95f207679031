// libFuzzer target: the configuration file's reader and validator on any bytes, over the
// build's board defaults. It must never crash, and a configuration it accepts must print
// as TOML that reads back to the same configuration and prints the same again.
#include <cstdlib>
#include <string_view>

#include "config/config.hpp"
#include "core/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace sh::config;
  static const Configured defaults = compiled_defaults();
  Configured read = defaults;
  try {
    apply_toml({reinterpret_cast<const char*>(data), size}, "fuzz.toml", read);
    validate(read);
  } catch (const sh::Error&) {
    return 0;
  }
  const std::string printed = to_toml(read.config);
  Configured again = defaults;
  apply_toml(printed, "printed.toml", again);  // an error here is a finding: it aborts
  validate(again);
  if (!(again.config == read.config) || to_toml(again.config) != printed) std::abort();
  return 0;
}
