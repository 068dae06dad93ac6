# gripd, the daemon: I/O around the service layer (options, logging, sd_notify,
# the SocketCAN event loop, the offline candump loop). Everything but main.c
# goes into gripd_daemon so that the tests can drive the loops in-process.
add_library(gripd_daemon STATIC
  daemon.c
  logging.c
  loop.c
  notify.c
  offline.c
  options.c
  state.c)
target_include_directories(gripd_daemon PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# the service (config_, service_, persist_, dbcuse_) and the CAN side it
# reads and writes (canio_, dbc_) directly; the core only through the service
target_link_libraries(gripd_daemon PUBLIC gripd_service gripd_can gripd_version)
target_compile_definitions(gripd_daemon PRIVATE
  GRIPD_DEFAULT_CONFIG="${CMAKE_INSTALL_FULL_SYSCONFDIR}/gripd/gripd.conf")

add_executable(gripd main.c)
target_link_libraries(gripd PRIVATE gripd_daemon)
install(TARGETS gripd RUNTIME DESTINATION ${CMAKE_INSTALL_SBINDIR})
