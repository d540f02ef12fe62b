# every third-party library Poise links, found once here (see docs/building.md)
set(QT_NO_CREATE_VERSIONLESS_TARGETS ON)  # PCL -> VTK defines Qt5 targets; avoid the Qt::Core clash

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(assimp REQUIRED)
find_package(fcl REQUIRED)
find_package(Qhull REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CLP REQUIRED IMPORTED_TARGET clp)

find_package(Qt6 6.4 REQUIRED COMPONENTS Core)
# the reproduction report's charts are drawn headless too: Qt Charts (and the Widgets it draws through).
# Debian's Qt6ChartsTargets.cmake links the versionless Qt::Core ... Qt::OpenGLWidgets, which
# QT_NO_CREATE_VERSIONLESS_TARGETS suppresses: define just those, as plain links to the Qt6 targets
find_package(Qt6 6.4 REQUIRED COMPONENTS Gui Widgets OpenGL OpenGLWidgets)
foreach(_qt Core Gui Widgets OpenGL OpenGLWidgets)
  if(NOT TARGET Qt::${_qt})
    add_library(Qt::${_qt} INTERFACE IMPORTED)
    set_target_properties(Qt::${_qt} PROPERTIES INTERFACE_LINK_LIBRARIES Qt6::${_qt})
  endif()
endforeach()
find_package(Qt6 6.4 REQUIRED COMPONENTS Charts)
if(POISE_BUILD_GUI)
  find_package(Qt6 6.4 REQUIRED COMPONENTS Gui Widgets OpenGL OpenGLWidgets)
endif()
if(POISE_BUILD_TESTS)
  find_package(Qt6 6.4 REQUIRED COMPONENTS Test)
endif()

# PCL (non-visual modules). Its imported targets drag VTK's Qt5 module onto the link line: strip it.
find_package(PCL 1.13 REQUIRED COMPONENTS common kdtree search io)
foreach(component common kdtree search io octree)
  if(TARGET pcl_${component})
    get_target_property(_links pcl_${component} INTERFACE_LINK_LIBRARIES)
    if(_links)
      list(FILTER _links EXCLUDE REGEX "GUISupportQt|Qt5|RenderingQt|ViewsQt")
      set_target_properties(pcl_${component} PROPERTIES INTERFACE_LINK_LIBRARIES "${_links}")
    endif()
  endif()
endforeach()

if(POISE_BUILD_GUI)
  # only non-Qt VTK modules: Debian's VTK Qt modules are built against Qt5
  set(POISE_VTK_MODULES
      VTK::CommonCore VTK::CommonDataModel VTK::CommonExecutionModel VTK::CommonTransforms
      VTK::FiltersSources VTK::FiltersCore VTK::RenderingCore VTK::RenderingOpenGL2 VTK::RenderingUI
      VTK::RenderingAnnotation VTK::RenderingFreeType VTK::InteractionStyle VTK::InteractionWidgets VTK::IOImage)
  find_package(VTK 9.1 REQUIRED COMPONENTS
      CommonCore CommonDataModel CommonExecutionModel CommonTransforms FiltersSources FiltersCore
      RenderingCore RenderingOpenGL2 RenderingUI RenderingAnnotation RenderingFreeType InteractionStyle InteractionWidgets IOImage)
endif()
