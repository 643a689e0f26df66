# The LAMMPS plugin: one shared object with a tiny registration file (LAMMPS examples/plugins).
add_library(bubblyplugin MODULE bubblyplugin.cpp fix_bubble_couple.cpp pair_dsmc_bubble.cpp
            fix_dsmc_bubble.cpp fix_bubble_wall.cpp
            fix_bubble_inject.cpp fix_bubble_forces.cpp output/bubble_series.cpp)
set_target_properties(bubblyplugin PROPERTIES PREFIX "" SUFFIX ".so"
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_include_directories(bubblyplugin PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(bubblyplugin SYSTEM PRIVATE ${LAMMPS_SOURCE_HEADERS})
target_compile_definitions(bubblyplugin PRIVATE LAMMPS_EXCEPTIONS LAMMPS_SMALLBIG)
# without unique symbols (GCC makes inline and template statics so) dlclose unloads the plugin
# in LAMMPS's destructor, where its unload hook still has MPI (bubblyplugin.cpp)
target_compile_options(bubblyplugin PRIVATE $<$<CXX_COMPILER_ID:GNU>:-fno-gnu-unique>)
# HDF5 for the bubbles' time series (output/), the library bubbly-flow writes its fields with
find_package(HDF5 REQUIRED COMPONENTS C)
target_include_directories(bubblyplugin SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(bubblyplugin PRIVATE bubbly_coupler LAMMPS::lammps MPI::MPI_CXX bubbly_warnings
                      ${HDF5_C_LIBRARIES})
