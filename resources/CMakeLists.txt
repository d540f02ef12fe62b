# desktop integration: the .desktop file, the AppStream metainfo (its release from the project version), the
# icon at the hicolor sizes (PNGs rendered once from poise.svg: `rsvg-convert -w S -h S poise.svg`), and the
# MIME types of scene and object files
configure_file(io.poise.Poise.metainfo.xml.in ${CMAKE_CURRENT_BINARY_DIR}/io.poise.Poise.metainfo.xml @ONLY)
install(FILES io.poise.Poise.desktop DESTINATION share/applications COMPONENT application)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/io.poise.Poise.metainfo.xml DESTINATION share/metainfo COMPONENT application)
install(FILES poise-mime.xml DESTINATION share/mime/packages RENAME poise.xml COMPONENT application)
install(FILES icons/poise.svg DESTINATION share/icons/hicolor/scalable/apps COMPONENT application)
foreach(size 16 22 24 32 48 64 128 256)
  install(FILES icons/hicolor/${size}x${size}/poise.png DESTINATION share/icons/hicolor/${size}x${size}/apps
          COMPONENT application)
endforeach()
