// libFuzzer target: the rig file beside a recorded sequence (rig.txt, `name = number`
// lines). Every failure must be an sh::Error; a rig it accepts must pass validate() and
// read back from its own text with the same size.
#include <cstdlib>
#include <string>

#include "core/error.hpp"
#include "input/rig.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  sh::StereoRig rig;
  try {
    rig = sh::rig_from_text(std::string(reinterpret_cast<const char*>(data), size), "rig.txt");
  } catch (const sh::Error&) {
    return 0;
  }
  rig.validate();
  const sh::StereoRig again = sh::rig_from_text(sh::to_text(rig), "written rig.txt");
  if (again.width != rig.width || again.height != rig.height) std::abort();
  return 0;
}
