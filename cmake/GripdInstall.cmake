# Install rules for everything a gateway needs besides the programs: DBC
# files, configurations, systemd units, networkd examples, manual pages; and
# for an embedder: libgripd.a, its headers and gripd.pc.
# Paths follow GNUInstallDirs, so a distribution build
#   cmake -DCMAKE_INSTALL_PREFIX=/usr ...  &&  DESTDIR=... cmake --install .
# puts gripd in /usr/sbin, the example configuration in /etc/gripd, the data
# in /usr/share/gripd and the units where systemd.pc says.
#
# The programs install themselves where they are defined: gripd (sbin) in
# src/daemon, gripsim (bin) in sim/, gripd-example and gripd-bench (bin) in
# src/tools. This file only looks at whether those targets exist (the
# install test expects exactly the ones that do).
include_guard(GLOBAL)
include(GNUInstallDirs)

# --- where systemd looks ------------------------------------------------------
# Default: the system unit folder that systemd.pc names (/lib/systemd/system
# on Debian 12, /usr/lib/systemd/system on merged-/usr distributions), else
# lib/systemd/system under the prefix. The networkd folder is its sibling.
set(_gripd_unitdir "lib/systemd/system")
find_package(PkgConfig QUIET)
if(PKG_CONFIG_FOUND)
  pkg_get_variable(_gripd_pc_unitdir systemd systemdsystemunitdir)
  if(_gripd_pc_unitdir)
    set(_gripd_unitdir "${_gripd_pc_unitdir}")
  endif()
endif()
set(GRIPD_SYSTEMD_UNITDIR "${_gripd_unitdir}" CACHE STRING
    "Where gripd.service goes (relative paths are under CMAKE_INSTALL_PREFIX)")
get_filename_component(_gripd_networkdir "${GRIPD_SYSTEMD_UNITDIR}/../network" ABSOLUTE
                       BASE_DIR "/")
if(NOT IS_ABSOLUTE "${GRIPD_SYSTEMD_UNITDIR}")
  file(RELATIVE_PATH _gripd_networkdir "/" "${_gripd_networkdir}")
endif()
set(GRIPD_SYSTEMD_NETWORKDIR "${_gripd_networkdir}" CACHE STRING
    "Where the systemd-networkd examples go (relative paths are under CMAKE_INSTALL_PREFIX)")
option(GRIPD_INSTALL_VCAN
       "Install 80-vcan0.netdev/.network active (a HIL bench image), not as .example files" OFF)

# --- the unit, with this build's paths ---------------------------------------
configure_file(${PROJECT_SOURCE_DIR}/systemd/gripd.service.in
               ${PROJECT_BINARY_DIR}/systemd/gripd.service @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/systemd/gripd.service
        DESTINATION ${GRIPD_SYSTEMD_UNITDIR})

# networkd: vcan0 for benches (inactive unless GRIPD_INSTALL_VCAN), can0 as an
# example; networkd reads only *.netdev and *.network, so *.example is inert.
if(GRIPD_INSTALL_VCAN)
  set(_gripd_vcan_suffix "")
else()
  set(_gripd_vcan_suffix ".example")
endif()
install(FILES systemd/80-vcan0.netdev DESTINATION ${GRIPD_SYSTEMD_NETWORKDIR}
        RENAME 80-vcan0.netdev${_gripd_vcan_suffix})
install(FILES systemd/80-vcan0.network DESTINATION ${GRIPD_SYSTEMD_NETWORKDIR}
        RENAME 80-vcan0.network${_gripd_vcan_suffix})
install(FILES systemd/80-can0.network.example DESTINATION ${GRIPD_SYSTEMD_NETWORKDIR})

# The real-time drop-in is an option an administrator copies into
# /etc/systemd/system/gripd.service.d/: documentation, not configuration.
install(FILES systemd/gripd.service.d/realtime.conf.example
        DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples)

# --- data and configuration ---------------------------------------------------
file(GLOB GRIPD_INSTALL_DBCS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/dbc/*.dbc)
install(FILES ${GRIPD_INSTALL_DBCS} DESTINATION ${CMAKE_INSTALL_DATADIR}/gripd/dbc)

# The car configurations keep their relative DBC paths: ../dbc/ resolves to
# datadir/gripd/dbc beside them. Their car DBCs are not part of gripd (they
# live in the shared data folder): gripd.conf(5) says where to put them.
file(GLOB GRIPD_INSTALL_CONFS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/conf/*.conf)
install(FILES ${GRIPD_INSTALL_CONFS} DESTINATION ${CMAKE_INSTALL_DATADIR}/gripd/conf)

# The example in sysconfdir is the configuration for gripd's own DBC (the one
# gripsim speaks), with the DBC paths made absolute: it is read from
# /etc/gripd, where ../dbc would mean nothing.
file(READ ${PROJECT_SOURCE_DIR}/conf/gripd-sim.conf _gripd_example)
string(REPLACE "=../dbc/" "=${CMAKE_INSTALL_FULL_DATADIR}/gripd/dbc/" _gripd_example
       "${_gripd_example}")
string(REPLACE "# Relative paths are resolved against this file's folder.\n"
       "# Relative paths would be resolved against this file's folder.\n"
       _gripd_example "${_gripd_example}")
file(WRITE ${PROJECT_BINARY_DIR}/conf/gripd.conf.example.tmp
     "# Example gripd configuration: copy to gripd.conf beside it and adapt.\n"
     "# Installed by gripd ${PROJECT_VERSION}; the original is conf/gripd-sim.conf.\n"
     "${_gripd_example}")
configure_file(${PROJECT_BINARY_DIR}/conf/gripd.conf.example.tmp
               ${PROJECT_BINARY_DIR}/conf/gripd.conf.example COPYONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${PROJECT_SOURCE_DIR}/conf/gripd-sim.conf)
# FULL: GNUInstallDirs maps sysconfdir to /etc (prefix /usr) only in the
# FULL form; the relative one would install into /usr/etc.
install(FILES ${PROJECT_BINARY_DIR}/conf/gripd.conf.example
        DESTINATION ${CMAKE_INSTALL_FULL_SYSCONFDIR}/gripd)

# --- the library, for programs that embed the estimator -----------------------
# libgripd.a, its public headers and gripd.pc:
#   cc prog.c $(pkg-config --cflags --libs gripd)
# Static only: the API puts the filter on the caller's storage (struct
# observer and friends), so any change inside a struct changes the ABI, and
# the scalar type (GRIPD_REAL) changes it too. A shared library with a
# versioned soname would promise a stability that 0.x does not keep; a
# program links the copy it was compiled against.
#
# One archive, not one per layer: libgripd.a (target gripd_all, src/) holds
# the objects of gripd_base, gripd_core, gripd_can and gripd_service, so an
# embedder's link line stays -lgripd and no order of four archives can go
# wrong. The layers are a rule of gripd's own build, not of its users: their
# header folders (include/<layer>/gripd/) merge into one includedir/gripd/.
install(TARGETS gripd_all ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
foreach(_gripd_layer base core can service)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/${_gripd_layer}/gripd
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
endforeach()
# ${prefix}-relative paths where GNUInstallDirs gives relative ones, so that
# PKG_CONFIG_SYSROOT_DIR works on a DESTDIR staging tree.
foreach(_gripd_pc_dir LIBDIR INCLUDEDIR)
  if(IS_ABSOLUTE "${CMAKE_INSTALL_${_gripd_pc_dir}}")
    set(GRIPD_PC_${_gripd_pc_dir} "${CMAKE_INSTALL_${_gripd_pc_dir}}")
  else()
    set(GRIPD_PC_${_gripd_pc_dir} "\${prefix}/${CMAKE_INSTALL_${_gripd_pc_dir}}")
  endif()
endforeach()
# The headers' scalar type must be the library's (include/core/gripd/real.h).
if(GRIPD_REAL STREQUAL "float")
  set(GRIPD_PC_CFLAGS " -DGRIPD_REAL_FLOAT=1")
else()
  set(GRIPD_PC_CFLAGS "")
endif()
# The prefix is the one of the install, not of the configure: written when
# installing, so that `cmake --install . --prefix DIR` gets a gripd.pc of DIR.
set(GRIPD_PC_PREFIX "@CMAKE_INSTALL_PREFIX@")
configure_file(${PROJECT_SOURCE_DIR}/cmake/gripd.pc.in ${PROJECT_BINARY_DIR}/gripd.pc.prefix-in @ONLY)
install(CODE "configure_file(\"${PROJECT_BINARY_DIR}/gripd.pc.prefix-in\" \"${PROJECT_BINARY_DIR}/gripd.pc\" @ONLY)")
install(FILES ${PROJECT_BINARY_DIR}/gripd.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# --- manual pages ---------------------------------------------------------------
foreach(_gripd_page gripd.8 gripd.conf.5 gripsim.1)
  string(REGEX REPLACE ".*\\.([0-9])$" "\\1" _gripd_section ${_gripd_page})
  install(FILES ${PROJECT_SOURCE_DIR}/docs/man/${_gripd_page}
          DESTINATION ${CMAKE_INSTALL_MANDIR}/man${_gripd_section})
endforeach()

# What the programs' own rules install, for the install test.
set(GRIPD_INSTALLED_PROGRAMS "")
foreach(_gripd_prog gripd:SBINDIR gripsim:BINDIR gripd-example:BINDIR gripd-bench:BINDIR)
  string(REPLACE ":" ";" _gripd_pair ${_gripd_prog})
  list(GET _gripd_pair 0 _gripd_t)
  list(GET _gripd_pair 1 _gripd_d)
  if(TARGET ${_gripd_t})
    list(APPEND GRIPD_INSTALLED_PROGRAMS "${CMAKE_INSTALL_${_gripd_d}}/${_gripd_t}")
  endif()
endforeach()
