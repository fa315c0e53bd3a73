# cmake --install into a prefix that is then moved, run with the source and
# build trees hidden, and cpack's .deb (docs/install.md). It installs this
# build tree (no rebuild): the programs must be built first (the whole build).
# Most of its time is cpack (strip, dpkg-shlibdeps, compression): about 80 s on
# the host build; slow. A sanitizer build is installed and relocated but not
# packaged (nobody ships it, and its cpack takes about 8 minutes).
set(_deb deb)
if(BETAMU_SANITIZE)
  set(_deb no-deb)
endif()
add_test(NAME install_relocated_and_deb
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_install.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR} ${_deb})
set_tests_properties(install_relocated_and_deb PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600 LABELS slow)
# Both tests run betamu-linux with the shim preloaded: under the sanitizers the
# shim comes before libasan in the library list (as in tests/drivers).
if(BETAMU_SANITIZE)
  set_property(TEST install_relocated_and_deb APPEND PROPERTY ENVIRONMENT
               "ASAN_OPTIONS=detect_leaks=0:alloc_dealloc_mismatch=0:verify_asan_link_order=0")
endif()

# The README's quick commands (betamu-sim, -replay, -decode, -batch, -linux on
# tools/vcan, tools/demo --list), under strace, open nothing outside the
# source tree, the build tree, TMPDIR and the system's directories, and write
# nothing outside the first three (docs/install.md).
add_test(NAME readme_commands_stay_in_clone
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_file_access.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
set(_env "VCANSHIM_LIB=$<TARGET_FILE:vcanshim>")
if(BETAMU_SANITIZE)
  list(APPEND _env "ASAN_OPTIONS=detect_leaks=0:alloc_dealloc_mismatch=0:verify_asan_link_order=0")
endif()
set_tests_properties(readme_commands_stay_in_clone PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120
                     ENVIRONMENT "${_env}")
