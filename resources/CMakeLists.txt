# desktop integration: .desktop file, AppStream metainfo, hicolor icon
install(FILES poise.desktop DESTINATION share/applications COMPONENT application)
install(FILES io.poise.Poise.metainfo.xml DESTINATION share/metainfo COMPONENT application)
install(FILES icons/poise.svg DESTINATION share/icons/hicolor/scalable/apps COMPONENT application)
