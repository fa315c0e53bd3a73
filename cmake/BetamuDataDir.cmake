# Where the programs find their shipped data (docs/install.md): relative to
# their own directory, never an absolute path compiled in.
#
# BETAMU_DATA_FROM_BIN: the data directory (DATADIR/betamu) relative to the
# programs' directory (BINDIR), both of GNUInstallDirs; normally
# ../share/betamu. firmware/config compiles it into betamu::config::data_dir().
#
# The build tree gets the same layout: BUILD/share/betamu (its bin/ and tests/
# are both one level below BUILD) holds symbolic links to the source tree's
# config/ folders, so a program in the build tree reads the source's data
# files as they are now, and an installed one reads PREFIX/share/betamu.
include(GNUInstallDirs)
foreach(_d CMAKE_INSTALL_BINDIR CMAKE_INSTALL_LIBDIR CMAKE_INSTALL_DATADIR)
  if(IS_ABSOLUTE "${${_d}}")
    message(FATAL_ERROR "${_d}=${${_d}} is absolute: a relocatable install needs it relative to the prefix")
  endif()
endforeach()
file(RELATIVE_PATH BETAMU_DATA_FROM_BIN "/${CMAKE_INSTALL_BINDIR}" "/${CMAKE_INSTALL_DATADIR}/betamu")
# The shim (a preloaded library, not a public one: a private directory) and
# its path relative to BINDIR, for the installed betamu-vcan.
set(BETAMU_SHIM_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/betamu")
file(RELATIVE_PATH BETAMU_SHIM_FROM_BIN "/${CMAKE_INSTALL_BINDIR}" "/${BETAMU_SHIM_INSTALL_DIR}")

# The installed data: DIR of share/betamu <- folder of the source tree.
set(BETAMU_DATA_FOLDERS
  vehicles  config/vehicles
  scenarios config/scenarios
  can       config/can)

cmake_path(ABSOLUTE_PATH BETAMU_DATA_FROM_BIN BASE_DIRECTORY "${PROJECT_BINARY_DIR}/bin" NORMALIZE
           OUTPUT_VARIABLE BETAMU_BUILD_DATA_DIR)
file(MAKE_DIRECTORY "${BETAMU_BUILD_DATA_DIR}")
set(_pairs ${BETAMU_DATA_FOLDERS})
while(_pairs)
  list(POP_FRONT _pairs _name _src)
  set(_link "${BETAMU_BUILD_DATA_DIR}/${_name}")
  if(IS_SYMLINK "${_link}" OR EXISTS "${_link}")
    file(REMOVE "${_link}")
  endif()
  file(CREATE_LINK "${PROJECT_SOURCE_DIR}/${_src}" "${_link}" SYMBOLIC)
endwhile()
