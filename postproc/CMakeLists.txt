# polydem_post reads what the solver writes (run.pvd, particle VTUs, mass.csv) and never links the
# solver: the only shared code is the header-only frame contract, solver/polydem/output_contract.hpp.

add_library(polydem_post
  polydem_post/discharge.cpp
  polydem_post/errors.cpp
  polydem_post/hopper_mass.cpp
  polydem_post/mass_csv.cpp
  polydem_post/number_text.cpp
  polydem_post/particle_frame.cpp
  polydem_post/run_collection.cpp
  polydem_post/time_window.cpp
  polydem_post/vtk_error_capture.cpp
)
target_include_directories(polydem_post PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}
  ${PROJECT_SOURCE_DIR}/solver
)
target_compile_features(polydem_post PUBLIC cxx_std_20)
# Only the VTK modules used: start-up time and build time grow with every module linked.
target_link_libraries(polydem_post PUBLIC VTK::CommonCore VTK::CommonDataModel VTK::IOXML)

add_executable(polydem-post cli/polydem_post.cpp)
target_link_libraries(polydem-post PRIVATE polydem_post Boost::program_options)
