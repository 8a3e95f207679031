# vm: real drivers in a VM (tools/vm-run: Debian's kernel under qemu-system-x86_64): a USB
# serial link (dummy_hcd + g_serial on /dev/ttyGS0 + cdc-acm on /dev/ttyACM0: the pose
# link, the package's udev rule) and V4L2 test devices (vivid: two cameras, an HDMI capture
# and output pair). Host builds only. The host test preset runs them; the others select no
# `vm` label. Downloads (once, about 75 MB of Debian packages) and the initramfs are cached in
# BUILD/vm. A missing prerequisite (qemu-system-x86, cpio, Debian's packages) exits 77:
# shown as skipped, the reason in the test's output. They share one VM slot.
option(STEREOHAND_VM_TESTS "The tests in a VM (label vm, host builds)" ON)
if(CMAKE_CROSSCOMPILING OR NOT STEREOHAND_VM_TESTS)
  return()
endif()

# The VMs run one at a time; they start first (COST), beside the host's other tests.
set(vm_properties LABELS vm SKIP_RETURN_CODE 77 TIMEOUT 400 RESOURCE_LOCK stereohand_vm COST 1000)

if(TARGET stereohand)
  # qemu's TCG emulates no AVX-512, which a -march=native build may use: the VM gets the
  # product's link code built for any x86-64 (the later -march wins).
  add_executable(vm_link_peer vm_link_peer.cpp
    ${CMAKE_SOURCE_DIR}/src/link/protocol.cpp ${CMAKE_SOURCE_DIR}/src/link/decoder.cpp
    ${CMAKE_SOURCE_DIR}/src/link/json.cpp ${CMAKE_SOURCE_DIR}/src/link/link_writer.cpp
    ${CMAKE_SOURCE_DIR}/src/link/link_latency.cpp
    ${CMAKE_SOURCE_DIR}/src/link/link_tools.cpp ${CMAKE_SOURCE_DIR}/platform/byte_link.cpp
    ${CMAKE_SOURCE_DIR}/platform/serial_port.cpp ${CMAKE_SOURCE_DIR}/platform/serial_baud_linux.cpp)
  target_include_directories(vm_link_peer PRIVATE ${CMAKE_SOURCE_DIR}/src ${CMAKE_SOURCE_DIR})
  target_compile_options(vm_link_peer PRIVATE -march=x86-64 -mtune=generic)
  target_link_libraries(vm_link_peer PRIVATE ZLIB::ZLIB Threads::Threads)
  add_test(NAME Vm.PoseLinkOverUsbSerial
    COMMAND ${CMAKE_SOURCE_DIR}/tools/vm-link-test ${CMAKE_BINARY_DIR})
  set_tests_properties(Vm.PoseLinkOverUsbSerial PROPERTIES ${vm_properties}
    ENVIRONMENT "STEREOHAND_VM_PEER=$<TARGET_FILE:vm_link_peer>")
endif()

# vm: our V4L2 capture against the kernel's vivid driver in the VM (two test cameras, an
# HDMI capture and output pair): streaming, the side-by-side split, pairing, a known frame
# looped back through vivid and compared, a 2560x720 side-by-side stream, bad requests
# and injected faults (tools/vm/vivid.sh). The probe is built for any x86-64, like the
# link peer.
add_executable(vm_v4l2_probe vm_v4l2_probe.cpp
  ${CMAKE_SOURCE_DIR}/platform/v4l2_device.cpp ${CMAKE_SOURCE_DIR}/platform/stereo_capture.cpp
  ${CMAKE_SOURCE_DIR}/platform/mjpeg_decoder.cpp ${CMAKE_SOURCE_DIR}/simd/colour.cpp)
target_include_directories(vm_v4l2_probe PRIVATE ${CMAKE_SOURCE_DIR}/src ${CMAKE_SOURCE_DIR})
target_include_directories(vm_v4l2_probe SYSTEM PRIVATE ${SIMDE_INCLUDE_DIR})
target_compile_options(vm_v4l2_probe PRIVATE -march=x86-64 -mtune=generic)
target_link_libraries(vm_v4l2_probe PRIVATE Threads::Threads ${TURBOJPEG_LIBRARY})
add_test(NAME Vm.V4l2Vivid
  COMMAND ${CMAKE_SOURCE_DIR}/tools/vm-run --preset vivid --cache ${CMAKE_BINARY_DIR}/vm
          --log ${CMAKE_BINARY_DIR}/vm/vivid-console.log --copy $<TARGET_FILE:vm_v4l2_probe>
          --env PROBE=$<TARGET_FILE:vm_v4l2_probe> ${CMAKE_SOURCE_DIR}/tools/vm/vivid.sh)
set_tests_properties(Vm.V4l2Vivid PROPERTIES ${vm_properties})

# vm: the package's udev rule (packaging/70-stereohand.rules) run by Debian's udevadm on
# the USB serial link's real devices: ModemManager is kept off both ports and the USB
# device, not off an unrelated port.
add_test(NAME Vm.UdevRuleKeepsModemManagerOff COMMAND ${CMAKE_SOURCE_DIR}/tools/vm-udev-test ${CMAKE_BINARY_DIR})
set_tests_properties(Vm.UdevRuleKeepsModemManagerOff PROPERTIES ${vm_properties})
