# The board (board/<name>.cmake) and the configuration (docs/CONFIG.md). A board file
# sets build settings (CPU flags, cache budget) and the defaults of the configuration it
# runs with; those become one TOML text, installed as /etc/stereohand/stereohand.toml and
# compiled in as the binary's defaults.
if(NOT STEREOHAND_BOARD)
  set(STEREOHAND_BOARD host-emulated)
endif()
set(STEREOHAND_CONFIG_FILE /etc/stereohand/stereohand.toml)

# What every board file sets (board/template.cmake says what each is).
set(sh_board_settings
  STEREOHAND_THREADS STEREOHAND_INPUT STEREOHAND_CAMERA_DEVICES STEREOHAND_CAMERA_WIDTH STEREOHAND_CAMERA_HEIGHT
  STEREOHAND_CAMERA_FPS STEREOHAND_CAMERA_FORMAT STEREOHAND_CALIBRATION STEREOHAND_LINK_TRANSPORT
  STEREOHAND_MEMORY_LIMIT_MIB)

# board/<board>.cmake in the caller's scope. What a board may leave out: the link's
# target (none), the overlay (none), the frames to run (0: until stopped) and the workers'
# CPUs (none).
macro(sh_include_board board)
  if(NOT EXISTS "${CMAKE_SOURCE_DIR}/board/${board}.cmake")
    message(FATAL_ERROR "no board/${board}.cmake")
  endif()
  foreach(setting ${sh_board_settings})
    unset(${setting})
  endforeach()
  set(STEREOHAND_LINK_DEVICE "")
  set(STEREOHAND_LINK_BAUD 115200)
  set(STEREOHAND_LINK_RTSCTS false)
  set(STEREOHAND_LINK_HOST "")
  set(STEREOHAND_LINK_PORT 5005)
  set(STEREOHAND_OVERLAY "")
  set(STEREOHAND_FRAMES 0)
  set(STEREOHAND_WORKER_CPUS "")
  include("${CMAKE_SOURCE_DIR}/board/${board}.cmake")
  foreach(setting ${sh_board_settings})
    if(NOT DEFINED ${setting})
      message(FATAL_ERROR "board/${board}.cmake does not set ${setting} (board/template.cmake lists them)")
    endif()
  endforeach()
endmacro()

# The configuration file of `board` at `out`, from src/config/stereohand.toml.in.
function(sh_board_toml board out)
  sh_include_board(${board})
  set(STEREOHAND_BOARD ${board})
  set(quoted "")
  foreach(device IN LISTS STEREOHAND_CAMERA_DEVICES)
    list(APPEND quoted "\"${device}\"")
  endforeach()
  list(JOIN quoted ", " devices)
  set(STEREOHAND_CAMERA_DEVICES_TOML "[${devices}]")
  list(JOIN STEREOHAND_WORKER_CPUS ", " worker_cpus)
  set(STEREOHAND_WORKER_CPUS_TOML "[${worker_cpus}]")
  configure_file(${CMAKE_SOURCE_DIR}/src/config/stereohand.toml.in ${out} @ONLY)
endfunction()

# Every board's configuration file (board/template.cmake's too) in `dir`, as <board>.toml.
function(sh_every_board_toml dir)
  file(GLOB boards CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/board/*.cmake)
  foreach(board_file ${boards})
    get_filename_component(board ${board_file} NAME_WE)
    sh_board_toml(${board} ${dir}/${board}.toml)
  endforeach()
endfunction()

# sh_config: the parser and validator (toml++, Debian's libtomlplusplus-dev, header-only:
# the board needs no runtime library for it), the build's board defaults compiled in, and
# the same defaults installed as the configuration file.
function(sh_config_library)
  find_path(TOMLPLUSPLUS_INCLUDE_DIR toml++/toml.h REQUIRED)
  set(toml ${CMAKE_BINARY_DIR}/stereohand.toml)
  sh_board_toml(${STEREOHAND_BOARD} ${toml})
  file(READ ${toml} STEREOHAND_DEFAULTS_TOML)
  configure_file(${CMAKE_SOURCE_DIR}/src/config/board_defaults.cpp.in ${CMAKE_BINARY_DIR}/board_defaults.cpp @ONLY)
  add_library(sh_config STATIC src/config/schema.cpp src/config/toml_io.cpp ${CMAKE_BINARY_DIR}/board_defaults.cpp)
  target_include_directories(sh_config SYSTEM PRIVATE ${TOMLPLUSPLUS_INCLUDE_DIR})
  target_link_libraries(sh_config PUBLIC sh_core)
  get_filename_component(config_dir ${STEREOHAND_CONFIG_FILE} DIRECTORY)
  install(FILES ${toml} DESTINATION ${config_dir})
endfunction()
