# The coupling library: knows MPI, not Trilinos or LAMMPS; linked into both programs.
add_library(bubbly_coupler STATIC
  src/box.cpp src/decomposition.cpp src/overlap.cpp src/handshake.cpp src/coupler.cpp
  src/text_file.cpp src/checkpoint.cpp src/contract.cpp)
target_include_directories(bubbly_coupler PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(bubbly_coupler PUBLIC MPI::MPI_CXX PRIVATE bubbly_warnings)
# linked into the LAMMPS plugin too, which must stay unloadable (particles/CMakeLists.txt)
target_compile_options(bubbly_coupler PRIVATE $<$<CXX_COMPILER_ID:GNU>:-fno-gnu-unique>)
