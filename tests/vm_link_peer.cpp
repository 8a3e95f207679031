// The product's link code (writer, serial sink, decoder) as a small program for the VM
// test: the VM's emulated CPU lacks what a -march=native build may use, and the whole
// product built again for it would cost CI a minute and a half.
//   vm_link_peer send FILE --link SPEC
//   vm_link_peer listen SOURCE --messages N
#include <cstdio>
#include <string>

#include "core/error.hpp"
#include "link/link_tools.hpp"

int main(int argc, char** argv) {
  const std::string command = argc > 1 ? argv[1] : "";
  try {
    if (command == "send" && argc == 5 && std::string(argv[3]) == "--link") {
      sh::link::send_recording(argv[2], argv[4]);
      return 0;
    }
    if (command == "listen" && argc == 5 && std::string(argv[3]) == "--messages") {
      sh::link::ListenOptions o;
      o.source = argv[2];
      o.messages = std::stol(argv[4]);
      sh::link::listen(o, stdout);
      return 0;
    }
  } catch (const sh::Error& e) {
    std::fprintf(stderr, "vm_link_peer: error: %s\n", e.what());
    return 1;
  }
  std::fprintf(stderr, "usage: vm_link_peer send FILE --link SPEC | listen SOURCE --messages N\n");
  return 2;
}
