# The Debian package, one per architecture (CPack DEB): `cmake --build --preset aarch64
# --target package` makes build/aarch64/stereohand_<version>_arm64.deb. It holds the
# binary, the systemd unit, the udev rule and the docs; every file under /etc is a
# conffile. Its dependencies come from dpkg-shlibdeps, run for the target architecture.
install(FILES packaging/stereohand.service DESTINATION /lib/systemd/system)
install(FILES packaging/70-stereohand.rules DESTINATION /lib/udev/rules.d)
install(FILES packaging/copyright docs/protocol.md DESTINATION share/doc/stereohand)

# The firmware's version as Debian spells one: v0.2-3-gabc1234-dirty is
# 0.2+3.gabc1234.dirty; a commit with no tag before it, abc1234, is 0.1+gabc1234.
if(firmware_version MATCHES "^v?([0-9]+\\.[0-9.]*[0-9])(-(.*))?$")
  set(deb_version "${CMAKE_MATCH_1}")
  if(CMAKE_MATCH_3)
    string(APPEND deb_version "+${CMAKE_MATCH_3}")
  endif()
else()
  set(deb_version "${PROJECT_VERSION}+g${firmware_version}")
endif()
string(REPLACE "-" "." deb_version "${deb_version}")

execute_process(COMMAND dpkg-architecture -t ${CMAKE_LIBRARY_ARCHITECTURE} -qDEB_HOST_ARCH
                OUTPUT_VARIABLE deb_arch OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET COMMAND_ERROR_IS_FATAL ANY)

set(STEREOHAND_PACKAGE_MAINTAINER "stereohand maintainers <stereohand@invalid>" CACHE STRING
    "The Debian package's Maintainer field")
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME stereohand)
set(CPACK_PACKAGE_VERSION "${deb_version}")
set(CPACK_PACKAGE_CONTACT "${STEREOHAND_PACKAGE_MAINTAINER}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "real-time 3D hand tracking from a passive stereo camera")
set(CPACK_PACKAGE_DESCRIPTION
    "Tracks a hand in 3D from a stereo camera (V4L2 or libcamera) on a small ARM board and sends its pose over a framed binary link (serial, USB gadget, UDP), as a systemd service.")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE "${deb_arch}")
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_STRIP_FILES ON)
set(CPACK_PROJECT_CONFIG_FILE "${CMAKE_SOURCE_DIR}/packaging/cpack_target.cmake")
set(CPACK_PRE_BUILD_SCRIPTS "${CMAKE_SOURCE_DIR}/packaging/conffiles.cmake")
include(CPack)
