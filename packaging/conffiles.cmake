# Run by cpack on the staged files: every file under /etc is a conffile, so that dpkg keeps
# the user's edits on an upgrade.
file(GLOB_RECURSE etc_files LIST_DIRECTORIES false RELATIVE "${CPACK_TEMPORARY_DIRECTORY}"
     "${CPACK_TEMPORARY_DIRECTORY}/etc/*")
if(etc_files)
  list(TRANSFORM etc_files PREPEND "/")
  list(JOIN etc_files "\n" conffiles)
  file(WRITE "${CPACK_TEMPORARY_DIRECTORY}/../conffiles" "${conffiles}\n")
  set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA "${CPACK_TEMPORARY_DIRECTORY}/../conffiles")
endif()
