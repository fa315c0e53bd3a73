# The programs' --version: the project version (project(VERSION) in the top
# CMakeLists.txt) and the git revision of the source tree, found at build time
# (every build re-runs cmake/version.cmake; the generated file changes, and
# the programs relink, only when the revision does). "unknown" outside a git
# checkout. Nothing generated here is committed: it lives in the build tree.
set(_gen ${CMAKE_CURRENT_BINARY_DIR}/generated/version_info.cpp)
add_custom_target(betamu_version_info
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${_gen}
          -DVERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${_gen}
  COMMENT "git revision for --version"
  VERBATIM)
add_library(betamu_version STATIC src/version.cpp ${_gen})
add_dependencies(betamu_version betamu_version_info)
target_include_directories(betamu_version PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(betamu_version PRIVATE CLI11::CLI11 betamu_host_flags)
