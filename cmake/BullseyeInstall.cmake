# cmake --install BUILD [--prefix P] puts
#   P/lib/libbullseye_core.a, P/include/bullseye/**.hpp,
#   P/lib/cmake/bullseye/ (find_package(bullseye) -> bullseye::core),
#   P/bin/bullseye (the command: report template, stylesheet and phantom are compiled
#   in, so it runs from any folder) and P/share/doc/bullseye/.
# Components: core (library, headers, package files) and cli (the command and docs).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(BULLSEYE_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/bullseye")

install(TARGETS bullseye_core EXPORT bullseyeTargets
        ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}" COMPONENT core)
install(DIRECTORY "${PROJECT_SOURCE_DIR}/src/"
        DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/bullseye" COMPONENT core
        FILES_MATCHING PATTERN "*.hpp")
install(EXPORT bullseyeTargets NAMESPACE bullseye::
        DESTINATION "${BULLSEYE_INSTALL_CMAKEDIR}" COMPONENT core)
configure_package_config_file("${PROJECT_SOURCE_DIR}/cmake/bullseyeConfig.cmake.in"
                              "${PROJECT_BINARY_DIR}/bullseyeConfig.cmake"
                              INSTALL_DESTINATION "${BULLSEYE_INSTALL_CMAKEDIR}")
# 0.x: a minor version may change the interface.
write_basic_package_version_file("${PROJECT_BINARY_DIR}/bullseyeConfigVersion.cmake"
                                 VERSION "${PROJECT_VERSION}" COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/bullseyeConfig.cmake"
              "${PROJECT_BINARY_DIR}/bullseyeConfigVersion.cmake"
        DESTINATION "${BULLSEYE_INSTALL_CMAKEDIR}" COMPONENT core)

if(TARGET bullseye)
  install(TARGETS bullseye RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}" COMPONENT cli)
  install(FILES "${PROJECT_SOURCE_DIR}/README.md" "${PROJECT_SOURCE_DIR}/BENCHMARKS.md"
          DESTINATION "${CMAKE_INSTALL_DOCDIR}" COMPONENT cli)
  install(DIRECTORY "${PROJECT_SOURCE_DIR}/docs/"
          DESTINATION "${CMAKE_INSTALL_DOCDIR}" COMPONENT cli)

  # cpack -G DEB in the build folder: a Debian package of the whole install.
  set(CPACK_PACKAGE_NAME "bullseye")
  set(CPACK_PACKAGE_VENDOR "bullseye developers")
  set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
      "Steerable-needle lung biopsy planning with robust start positions (research use only)")
  set(CPACK_GENERATOR "DEB")
  set(CPACK_DEBIAN_PACKAGE_MAINTAINER "bullseye developers")
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
  set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
  include(CPack)
endif()
