# libvcanshim.so: user-space SocketCAN raw sockets over loopback multicast,
# loaded with LD_PRELOAD (tools/vcan). Lands in build/<preset>/lib.
if(BETAMU_ECU)
  return()
endif()
add_library(vcanshim SHARED vcanshim.c)
target_compile_options(vcanshim PRIVATE -Wall -Wextra -Werror -Wshadow)
target_link_libraries(vcanshim PRIVATE ${CMAKE_DL_LIBS} pthread)
# Never instrument the shim: a preloaded library must not need the sanitizer
# runtime (it is loaded before the program's own libasan).
set_property(TARGET vcanshim PROPERTY COMPILE_OPTIONS -Wall -Wextra -Werror -Wshadow)
set_property(TARGET vcanshim PROPERTY LINK_OPTIONS "")
