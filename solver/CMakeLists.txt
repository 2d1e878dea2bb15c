# Every .cpp under polydem/ is part of the engine: a new file needs no edit here.
file(GLOB POLYDEM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/polydem/*.cpp)
add_library(polydem ${POLYDEM_SOURCES})
target_include_directories(polydem PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(polydem PRIVATE POLYDEM_VERSION="${PROJECT_VERSION}")
# Where the shipped meshes are looked for when a scene does not say (shipped_data.hpp): one file only.
include(GNUInstallDirs)
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/polydem/shipped_data.cpp PROPERTIES COMPILE_DEFINITIONS
  "POLYDEM_INSTALLED_MESH_DIR=\"${CMAKE_INSTALL_FULL_DATADIR}/polydem/meshes\";POLYDEM_SOURCE_MESH_DIR=\"${PROJECT_SOURCE_DIR}/meshes\"")
target_link_libraries(polydem
  PUBLIC Eigen3::Eigen TBB::tbb
  PRIVATE Boost::program_options VTK::CommonCore VTK::CommonDataModel VTK::IOXML VTK::IOGeometry)

add_executable(polydem-solve cli/polydem_solve.cpp)
target_link_libraries(polydem-solve PRIVATE polydem Boost::program_options)

# cmake --install build [--prefix DIR]: the two tools, and the shipped scenes and shapes under
# share/polydem/ (hoppers/ beside meshes/, so the scenes' default particles.mesh_dir = ../meshes holds).
install(TARGETS polydem-solve RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/meshes/ DESTINATION ${CMAKE_INSTALL_DATADIR}/polydem/meshes
        FILES_MATCHING PATTERN "*.obj" PATTERN "*.stl" PATTERN "*.clu" PATTERN "*.md")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/hoppers/ DESTINATION ${CMAKE_INSTALL_DATADIR}/polydem/hoppers
        FILES_MATCHING PATTERN "*.cfg" PATTERN "*.md" PATTERN "*.png")
