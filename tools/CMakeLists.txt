# Programs that generate committed inputs (meshes/); rerun them to reproduce those files.
add_executable(polydem-make-polyhedra make_polyhedra.cpp)
target_link_libraries(polydem-make-polyhedra PRIVATE Eigen3::Eigen Boost::program_options)
target_include_directories(polydem-make-polyhedra PRIVATE ${PROJECT_SOURCE_DIR}/solver)

add_executable(polydem-make-clusters make_clusters.cpp)
target_link_libraries(polydem-make-clusters PRIVATE polydem Boost::program_options)
