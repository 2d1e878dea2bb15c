# Programs that generate committed inputs (meshes/); rerun them to reproduce those files.
add_executable(polydem-make-polyhedra make_polyhedra.cpp)
target_link_libraries(polydem-make-polyhedra PRIVATE Eigen3::Eigen Boost::program_options)
target_include_directories(polydem-make-polyhedra PRIVATE ${PROJECT_SOURCE_DIR}/solver)

# The sphere-fit generator of the cluster templates; the solver only reads its .clu files.
add_library(polydem-sphere-fit STATIC sphere_fit.cpp)
target_include_directories(polydem-sphere-fit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(polydem-sphere-fit PUBLIC polydem)

add_executable(polydem-make-clusters make_clusters.cpp)
target_link_libraries(polydem-make-clusters PRIVATE polydem-sphere-fit Boost::program_options)
