# `cmake --install BUILD --prefix PREFIX` and `cpack -G DEB` (docs/install.md).
# Everything lands relative to PREFIX (GNUInstallDirs), and the programs find
# their data relative to themselves (cmake/BetamuDataDir.cmake), so a moved
# prefix still works.

# The programs of docs/interfaces.md, and the generator of the ECU build's
# parameter header (docs/ecu.md). The source tree's own tools (benchmarks,
# change indicator) are not installed.
set(BETAMU_INSTALLED_PROGRAMS
  betamu-linux betamu-replay betamu-sim betamu-decode betamu-eval betamu-batch betamu-config-gen)
install(TARGETS ${BETAMU_INSTALLED_PROGRAMS} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS vcanshim LIBRARY DESTINATION ${BETAMU_SHIM_INSTALL_DIR})

# betamu-vcan: tools/vcan with the line that locates the shim rewritten to the
# installed shim, relative to the script's own directory.
file(READ "${PROJECT_SOURCE_DIR}/tools/vcan" _vcan)
set(_from [=[shim=$here/../build/host/lib/libvcanshim.so]=])
string(FIND "${_vcan}" "${_from}" _at)
if(_at LESS 0)
  message(FATAL_ERROR "tools/vcan: the line '${_from}' that the install rule rewrites is missing")
endif()
string(REPLACE "${_from}" "shim=$here/${BETAMU_SHIM_FROM_BIN}/libvcanshim.so" _vcan "${_vcan}")
string(REPLACE "tools/vcan" "betamu-vcan" _vcan "${_vcan}")
file(WRITE "${PROJECT_BINARY_DIR}/install/betamu-vcan" "${_vcan}")
set_property(DIRECTORY "${PROJECT_SOURCE_DIR}" APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             "${PROJECT_SOURCE_DIR}/tools/vcan")
install(PROGRAMS "${PROJECT_BINARY_DIR}/install/betamu-vcan" DESTINATION ${CMAKE_INSTALL_BINDIR})

set(_pairs ${BETAMU_DATA_FOLDERS})
while(_pairs)
  list(POP_FRONT _pairs _name _src)
  install(DIRECTORY "${PROJECT_SOURCE_DIR}/${_src}/" DESTINATION "${CMAKE_INSTALL_DATADIR}/betamu/${_name}")
endwhile()
install(FILES "${PROJECT_SOURCE_DIR}/README.md" DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY "${PROJECT_SOURCE_DIR}/docs/" DESTINATION ${CMAKE_INSTALL_DOCDIR})

# cpack -G DEB: a Debian 12 package `betamu` installing under /usr.
set(CPACK_PACKAGE_NAME betamu)
set(CPACK_PACKAGE_VENDOR "betamu")
set(BETAMU_DEB_MAINTAINER "betamu maintainers <maintainers@betamu.invalid>" CACHE STRING
    "Maintainer field of the .deb (NAME <EMAIL>); set it to whoever publishes the package")
set(CPACK_PACKAGE_CONTACT "${BETAMU_DEB_MAINTAINER}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "Body slip angle and road friction estimation from an EV's CAN bus (firmware on Linux, replay, simulator)")
set(CPACK_PACKAGE_DESCRIPTION
    "betamu estimates the body slip angle beta and the road friction coefficient mu from an electric vehicle's CAN bus with a nonlinear observer. This package holds the firmware on Linux SocketCAN (betamu-linux), the deterministic log replay (betamu-replay, betamu-batch, betamu-decode), the vehicle simulator (betamu-sim), the evaluation (betamu-eval), the user-space vcan shim (betamu-vcan), the default vehicle, the scenarios and the DBC.")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # betamu_VERSION_ARCH.deb
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${CPACK_PACKAGE_CONTACT}")
# Depends from the programs' ELF dependencies (dpkg-shlibdeps: libc6,
# libstdc++6, libgcc-s1, libtomlplusplus3, zlib1g on Debian 12); can-utils is
# what betamu-vcan is mostly used with; util-linux (unshare, nsenter, flock)
# and iproute2 (ip) for `betamu-vcan --ns`.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "can-utils, iproute2")
include(CPack)
