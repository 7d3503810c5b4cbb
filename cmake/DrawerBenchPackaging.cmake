# The Debian package (CPack DEB): drawerctl, drawerbench (when the GUI is built), the desktop
# entry, the icon and the AppStream metainfo. Shared-library dependencies are computed by
# dpkg-shlibdeps from the installed binaries. `cpack --config build/<preset>/CPackConfig.cmake`
# or packaging/check-package.sh builds it.
include(GNUInstallDirs)

if(DRAWERBENCH_BUILD_GUI)
  install(FILES ${PROJECT_SOURCE_DIR}/packaging/desktop/drawerbench.desktop
          DESTINATION ${CMAKE_INSTALL_DATADIR}/applications)
  install(FILES ${PROJECT_SOURCE_DIR}/packaging/desktop/drawerbench.svg
          DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps)
  install(FILES ${PROJECT_SOURCE_DIR}/packaging/desktop/io.github.drawerbench.DrawerBench.metainfo.xml
          DESTINATION ${CMAKE_INSTALL_DATADIR}/metainfo)
endif()

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME drawerbench)
set(CPACK_PACKAGE_VENDOR "DrawerBench")
set(CPACK_PACKAGE_CONTACT "DrawerBench engineers <drawerbench@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_INSTALL_DIRECTORY /usr)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
    "Teach a UR5 to open a drawer from one demonstration\n DrawerBench records a person opening a drawer with an RGB-D wrist camera,\n detects the drawer, plans the grasp and drives a UR5 with a Robotiq gripper\n under force control. drawerctl is the command-line tool, drawerbench the\n workbench GUI; both include a simulated cell that speaks the robot's protocols.")
set(CPACK_STRIP_FILES ON)
include(CPack)
