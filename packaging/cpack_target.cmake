# Read by cpack: dpkg-shlibdeps resolves the binary's libraries for the package's
# architecture (the cross builds' target libraries are installed multiarch).
set(ENV{DEB_HOST_ARCH} "${CPACK_DEBIAN_PACKAGE_ARCHITECTURE}")
