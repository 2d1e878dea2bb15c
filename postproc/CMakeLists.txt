# polydem_post reads what the solver writes (run.pvd, particle VTUs, mass.csv, run.json) and never links
# the solver: the only shared code is the header-only frame contract, solver/polydem/output_contract.hpp.

file(GLOB POLYDEM_POST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/polydem_post/*.cpp)
# The chart is the only code that renders; it links VTK's rendering modules, which the readers do not need.
list(REMOVE_ITEM POLYDEM_POST_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/polydem_post/mass_plot.cpp)
add_library(polydem_post ${POLYDEM_POST_SOURCES})
target_include_directories(polydem_post PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}
  ${PROJECT_SOURCE_DIR}/solver
)
target_compile_features(polydem_post PUBLIC cxx_std_20)
# Only the VTK modules used: start-up time and build time grow with every module linked.
target_link_libraries(polydem_post PUBLIC VTK::CommonCore VTK::CommonDataModel VTK::IOXML)

# `polydem-post plot`: VTK's chart classes drawn in an off-screen render window and saved as PNG. Debian's
# ParaView build of VTK renders through X (an Xvfb server is enough; see postproc/DESIGN.md).
# The VTK targets were imported at the top level, so the packages the rendering modules link (X11,
# Freetype, GLEW) must be visible there too: their targets are made global. Debian ships GLEW's library
# with ParaView but not its headers (which only VTK's own build needed), so its target is made by hand.
find_package(X11 REQUIRED GLOBAL)
find_package(Freetype REQUIRED GLOBAL)
if(NOT TARGET GLEW::GLEW)
  find_library(POLYDEM_GLEW_LIBRARY NAMES GLEW libGLEW.so.2.2 REQUIRED)
  add_library(GLEW::GLEW UNKNOWN IMPORTED GLOBAL)
  set_target_properties(GLEW::GLEW PROPERTIES IMPORTED_LOCATION ${POLYDEM_GLEW_LIBRARY})
endif()
# ChartsCore's private dependencies reach ParaView's MPI module, whose interface names MPI::MPI_C. Nothing
# here calls MPI and the shared libraries carry their own dependency on libmpi, so an empty stand-in
# satisfies CMake without requiring the MPI development package.
if(NOT TARGET MPI::MPI_C)
  add_library(MPI::MPI_C INTERFACE IMPORTED GLOBAL)
endif()
find_package(VTK 9.1 REQUIRED COMPONENTS ChartsCore ViewsContext2D RenderingContext2D RenderingContextOpenGL2
             RenderingCore RenderingOpenGL2 RenderingFreeType IOImage
             PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/paraview-5.11/vtk)
add_library(polydem_post_plot ${CMAKE_CURRENT_SOURCE_DIR}/polydem_post/mass_plot.cpp)
target_link_libraries(polydem_post_plot
  PUBLIC polydem_post
  PRIVATE VTK::ChartsCore VTK::ViewsContext2D VTK::RenderingContext2D VTK::RenderingContextOpenGL2
          VTK::RenderingCore VTK::RenderingOpenGL2 VTK::RenderingFreeType VTK::IOImage)

# The executable is every file under cli/: one file per subcommand group may be added without an edit here.
file(GLOB POLYDEM_POST_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(polydem-post ${POLYDEM_POST_CLI_SOURCES})
target_link_libraries(polydem-post PRIVATE polydem_post polydem_post_plot Boost::program_options)
# VTK's rendering back ends (OpenGL render window, context device, fonts) register through module
# initialisation, compiled into the file that includes the rendering headers; without it the chart has
# no window or device to draw with.
vtk_module_autoinit(TARGETS polydem_post_plot MODULES VTK::ChartsCore VTK::ViewsContext2D VTK::RenderingContext2D
                    VTK::RenderingContextOpenGL2 VTK::RenderingCore VTK::RenderingOpenGL2 VTK::RenderingFreeType
                    VTK::IOImage)
install(TARGETS polydem-post RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
