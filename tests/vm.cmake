# vm: a real USB serial link in one VM (tools/vm-usb-serial: Debian's kernel under
# qemu-system-x86_64, dummy_hcd + g_serial on /dev/ttyGS0 + cdc-acm on /dev/ttyACM0). Host
# builds only. The host test preset runs them; the others select no `vm` label.
# Downloads (once, about 72 MB of Debian packages) and the initramfs are cached in
# BUILD/vm. A missing prerequisite (qemu-system-x86, cpio, Debian's packages) exits 77:
# shown as skipped, the reason in the test's output. The two share one VM slot.
option(STEREOHAND_VM_TESTS "The tests in a VM (label vm, host builds)" ON)
if(CMAKE_CROSSCOMPILING OR NOT STEREOHAND_VM_TESTS)
  return()
endif()

add_test(NAME Vm.UsbSerialSmoke
  COMMAND ${CMAKE_SOURCE_DIR}/tools/vm-usb-serial --cache ${CMAKE_BINARY_DIR}/vm
          --log ${CMAKE_BINARY_DIR}/vm/smoke-console.log
          ${CMAKE_SOURCE_DIR}/tools/vm/usb-serial-smoke.sh)
set_tests_properties(Vm.UsbSerialSmoke PROPERTIES
  LABELS vm SKIP_RETURN_CODE 77 TIMEOUT 400 RESOURCE_LOCK stereohand_vm)

if(TARGET stereohand)
  set(vm_binary $<TARGET_FILE:stereohand>)
  if(STEREOHAND_NATIVE)
    # qemu's TCG emulates no AVX-512: a -march=native binary from a host that has it dies
    # of SIGILL in the VM before main. The VM test gets a build of its own without it.
    include(ExternalProject)
    ExternalProject_Add(stereohand-vm
      SOURCE_DIR ${CMAKE_SOURCE_DIR}
      BINARY_DIR ${CMAKE_BINARY_DIR}/vm-build
      CMAKE_ARGS -DCMAKE_BUILD_TYPE=Release -DSTEREOHAND_NATIVE=OFF -DSTEREOHAND_TESTS=OFF
                 -DSTEREOHAND_BENCHMARKS=OFF
      BUILD_COMMAND ${CMAKE_COMMAND} --build <BINARY_DIR> --target stereohand
      INSTALL_COMMAND ""
      BUILD_ALWAYS ON)
    set(vm_binary ${CMAKE_BINARY_DIR}/vm-build/stereohand)
  endif()
  add_test(NAME Vm.PoseLinkOverUsbSerial
    COMMAND ${CMAKE_SOURCE_DIR}/tools/vm-link-test ${CMAKE_BINARY_DIR})
  set_tests_properties(Vm.PoseLinkOverUsbSerial PROPERTIES
    LABELS vm SKIP_RETURN_CODE 77 TIMEOUT 400 RESOURCE_LOCK stereohand_vm
    ENVIRONMENT "STEREOHAND_BINARY=${vm_binary}")
endif()
