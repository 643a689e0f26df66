find_package(GTest REQUIRED)
add_executable(bubbly_unit_tests
  unit/test_decomposition.cpp unit/test_overlap.cpp unit/test_fixed_sum.cpp
  unit/test_handshake.cpp unit/test_input.cpp unit/test_stencils.cpp unit/test_kinetics.cpp
  unit/test_closures.cpp unit/test_filter.cpp unit/test_checkpoint.cpp unit/test_sparger.cpp
  unit/test_mapping.cpp)
target_include_directories(bubbly_unit_tests PRIVATE ${PROJECT_SOURCE_DIR}/particles)
target_link_libraries(bubbly_unit_tests PRIVATE bubbly_coupler bubbly_flow_input GTest::gtest_main bubbly_warnings)
target_compile_definitions(bubbly_unit_tests PRIVATE BUBBLY_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}")
include(GoogleTest)
gtest_discover_tests(bubbly_unit_tests PROPERTIES LABELS unit)

# --- coupled runs: bubbly-flow and LAMMPS in one mpirun (tests/coupling/selftest.py) ---------
# Debian's python3 carries numpy and h5py (scripts/setup.sh installs them); prefer it over
# any other python3 on the PATH
find_program(BUBBLY_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT BUBBLY_PYTHON)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  set(BUBBLY_PYTHON ${Python3_EXECUTABLE})
endif()
function(bubbly_coupled_test name labels)
  add_test(NAME ${name}
           COMMAND ${BUBBLY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/coupling/selftest.py
                   --flow $<TARGET_FILE:bubbly-flow> --lmp ${BUBBLY_TEST_LAMMPS}
                   --plugin $<TARGET_FILE:bubblyplugin> ${ARGN})
  set_tests_properties(${name} PROPERTIES LABELS "${labels}" TIMEOUT 120)
endfunction()

# A:B layouts with LAMMPS bricks: exact fields, exact totals, bitwise-equal deposit checksum
foreach(layout 1:1 2:2 2:3 3:2 1:4 4:1 5:3)
  string(REPLACE ":" ";" ab ${layout})
  list(GET ab 0 a)
  list(GET ab 1 b)
  bubbly_coupled_test(coupling_selftest_brick_${a}_${b} "mpi;regression" -A ${a} -B ${b} --style brick)
endforeach()
foreach(layout 2:3 3:2 1:4)
  string(REPLACE ":" ";" ab ${layout})
  list(GET ab 0 a)
  list(GET ab 1 b)
  bubbly_coupled_test(coupling_selftest_tiled_${a}_${b} "mpi;regression" -A ${a} -B ${b} --style tiled)
endforeach()
# LAMMPS moves its sub-domain boundaries: between runs (balance) and during a run (fix balance)
foreach(style brick tiled)
  foreach(how command fix)
    bubbly_coupled_test(coupling_selftest_${style}_balance_${how} "mpi;regression"
                        -A 2 -B 3 --style ${style} --balance ${how})
  endforeach()
endforeach()
bubbly_coupled_test(coupling_selftest_tiled_balance_fix_3_4 "mpi;regression" -A 3 -B 4 --style tiled --balance fix)
# periodic grids (issue 11): LAMMPS boxes reach past the grid, their cells there are images;
# every value exact and the deposit checksum of every layout the 1:1 one's
bubbly_coupled_test(coupling_selftest_periodic_xy_2_3 "mpi;regression" -A 2 -B 3 --periodic xy)
bubbly_coupled_test(coupling_selftest_periodic_xy_1_4_tiled "mpi;regression" -A 1 -B 4 --periodic xy --style tiled)
bubbly_coupled_test(coupling_selftest_periodic_xyz_5_3 "mpi;regression" -A 5 -B 3 --periodic xyz)
bubbly_coupled_test(coupling_selftest_periodic_xyz_3_4_balance_fix "mpi;regression"
                    -A 3 -B 4 --periodic xyz --style tiled --balance fix)

# failures: each must end the whole job non-zero within 30 s, with its message, under the default
# watchdog (before the coupling starts, mid-run, at the first and the last step)
foreach(fault domain dt lammps-error flow-abort lammps-short flow-short lammps-stall two-couplings
              lammps-error-start lammps-error-end flow-abort-first flow-abort-last)
  bubbly_coupled_test(coupling_failure_${fault} "mpi;failure" -A 2 -B 3 --fault ${fault} --time-limit 30)
endforeach()

# --- bubbly-flow command line -----------------------------------------------------------------
function(bubbly_cli_test name regex)
  add_test(NAME ${name}
           COMMAND ${CMAKE_COMMAND} -DREGEX=${regex} -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_failure.cmake
                   -- $<TARGET_FILE:bubbly-flow> ${ARGN})
  set_tests_properties(${name} PROPERTIES LABELS "unit" TIMEOUT 30)
endfunction()
add_test(NAME flow_check_default_case
         COMMAND $<TARGET_FILE:bubbly-flow> --check ${PROJECT_SOURCE_DIR}/cases/coupling-selftest/case.toml)
set_tests_properties(flow_check_default_case PROPERTIES LABELS "unit" PASS_REGULAR_EXPRESSION "OK: grid 12 x 10 x 9")
bubbly_cli_test(flow_cli_unknown_key "misspelt.toml:10: \\[time\\] unknown key 'stepz' \\(did you mean 'steps'"
                --check ${CMAKE_CURRENT_SOURCE_DIR}/data/misspelt.toml)
bubbly_cli_test(flow_cli_bad_override "--set time.dt: \\[time\\] dt: value -1 out of range: must be > 0"
                --check ${PROJECT_SOURCE_DIR}/cases/coupling-selftest/case.toml --set time.dt=-1)
bubbly_cli_test(flow_cli_missing_file "case.toml.missing" --check case.toml.missing)
bubbly_cli_test(flow_cli_outlet_off_face
                "outlet_off_face.toml:19: \\[\\[outlet\\]\\] #1 hi: the rectangle y in \\[0.05, 0.2\\] m lies off face x_hi, which spans y in \\[0, 0.15\\], z in \\[0, 0.45\\] m"
                --check ${CMAKE_CURRENT_SOURCE_DIR}/data/outlet_off_face.toml)
bubbly_cli_test(flow_cli_outlet_unknown_face
                "outlet_unknown_face.toml:16: \\[\\[outlet\\]\\] #1 face: 'z_top' is not a valid choice; valid choices: x_lo, x_hi, y_lo, y_hi, z_lo, z_hi"
                --check ${CMAKE_CURRENT_SOURCE_DIR}/data/outlet_unknown_face.toml)
bubbly_cli_test(flow_cli_outlet_periodic_face
                "outlet_periodic_face.toml:19: \\[\\[outlet\\]\\] #1 face: 'x_lo' is periodic; an outlet needs a wall or slip face"
                --check ${CMAKE_CURRENT_SOURCE_DIR}/data/outlet_periodic_face.toml)
bubbly_cli_test(flow_cli_periodic_one_side
                "--set boundary.z_lo: \\[boundary\\] z_lo: periodic on one side only: set both z_lo and z_hi"
                --check ${PROJECT_SOURCE_DIR}/cases/coupling-selftest/case.toml --set "boundary.z_lo=\"periodic\"")
bubbly_coupled_test(coupling_selftest_mpicolor_long_form "mpi" -A 2 -B 2 --color-flag=-mpicolor)

# LAMMPS alone with the coupling fix: a clear error, not a hang
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/in.alone
     "plugin load $<TARGET_FILE:bubblyplugin>\nunits si\nregion b block 0 1 0 1 0 1\ncreate_box 1 b\n"
     "fix cpl all bubble/couple substeps 4\n")
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/in.alone.lmp INPUT ${CMAKE_CURRENT_BINARY_DIR}/in.alone)
add_test(NAME lammps_couple_fix_without_flow
         COMMAND ${CMAKE_COMMAND} "-DREGEX=Fix bubble/couple needs LAMMPS started beside bubbly-flow"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_failure.cmake
                 -- ${BUBBLY_TEST_LAMMPS} -in ${CMAKE_CURRENT_BINARY_DIR}/in.alone.lmp -log none)
set_tests_properties(lammps_couple_fix_without_flow PROPERTIES LABELS "unit;failure" TIMEOUT 30)

# --- the liquid alone: validation against reference solutions -------------------------------
function(bubbly_flow_check name labels)
  add_test(NAME ${name}
           COMMAND ${BUBBLY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/flow/flow_checks.py
                   --flow $<TARGET_FILE:bubbly-flow> --root ${PROJECT_SOURCE_DIR} ${ARGN})
  set_tests_properties(${name} PROPERTIES LABELS "${labels}" TIMEOUT 900)
endfunction()
# Ghia et al. 1982 centrelines; the grid and time step are stated in the test's output
bubbly_flow_check(flow_cavity_re100_ghia "regression" cavity --re 100 --cells 32 --tolerance 0.02)
bubbly_flow_check(flow_cavity_re1000_ghia "regression" cavity --re 1000 --cells 64 --tolerance 0.03)
# the lid-driven cube at Re = 1000 with QUICK convection against Albensoeder & Kuhlmann (2005):
# largest centreline deviation 0.131 / 0.095 on 16^3 / 24^3 (order 0.79; 0.066 on 32^3, order
# 1.0 from 16^3), bench/cavity3d_accuracy.sh puts Barton, central and icoFoam beside it
bubbly_flow_check(flow_cube_re1000_albensoeder "regression" --set "solver.convection=\"quick\""
                  cube --cells 16 24 --tolerance 0.1 --min-order 0.7)
bubbly_flow_check(flow_taylor_green_order "regression" taylor-green --cells 16 32 64 --min-order 1.8)
# the Vreman model's dissipation in a Taylor-Green vortex against its analytic integral (deviation
# 3.2% / 0.89% / 0.27% on 16^2 / 32^2 / 64^2: second order)
bubbly_flow_check(flow_vreman_dissipation "regression" vreman --cells 32 --cs 0.5 --tolerance 0.02)
# the multigrid preconditioner does the same arithmetic on any layout: the same CG iterations
bubbly_flow_check(flow_rank_independence "mpi;regression" ranks --ranks 1 2 3 4 5 7 --tolerance 1e-6
                  --max-iteration-spread 1)
bubbly_flow_check(flow_rank_independence_quick "mpi;regression" --set "solver.convection=\"quick\""
                  ranks --ranks 1 3 --tolerance 1e-6 --max-iteration-spread 1)
bubbly_flow_check(flow_rank_independence_amg "mpi;regression" --set "solver.pressure_preconditioner=\"amg\""
                  ranks --ranks 1 2 5 --tolerance 1e-6 --max-iteration-spread 3)
# the pressure equation by GMRES instead of CG: the same validation and layout independence
bubbly_flow_check(flow_cavity_re100_ghia_pressure_gmres "regression" --set "solver.pressure_solver=\"gmres\""
                  cavity --re 100 --cells 32 --tolerance 0.02)
bubbly_flow_check(flow_rank_independence_pressure_gmres "mpi;regression"
                  --set "solver.pressure_solver=\"gmres\"" ranks --ranks 1 2 5 --tolerance 1e-6
                  --max-iteration-spread 1)
bubbly_flow_check(flow_restart "mpi;regression" restart --ranks 2 3)
bubbly_flow_check(flow_time_averages "regression" averages --cells 64 --ranks 2)
bubbly_flow_check(flow_variable_liquid_fraction "mpi;regression" porosity --ranks 1 3)
# inflow and pressure outlets: Poiseuille (profile and 12 mu U L / H^2, second order) and a
# developing channel; the volume balance through outlet patches on 1, 3 and 4 ranks
bubbly_flow_check(flow_channel_poiseuille "regression" channel --cells 8 16 --tolerance 0.01)
bubbly_flow_check(flow_outlet_patch_mass "mpi;regression" outlet-patch --ranks 1 3 4 --tolerance 1e-8
                  --imbalance 1e-10)
# an output that cannot be written (the field index on a full disk) ends the run with the file
# and the cause, and the index written before stays whole
bubbly_flow_check(flow_output_disk_full "mpi;failure" disk-full --ranks 2)

# the same validation with [solver] scheme = "simple" (seed §3.3.1): the cavity at 10x the
# explicit viscous time-step limit (CFL > 1), the spatial order at a small dt (backward Euler
# is first order in time), rank independence with tight tolerances (iteration counts printed),
# the liquid volume through outlets to solver tolerance, Poiseuille, restart
set(simple_scheme --set "solver.scheme=\"simple\"")
bubbly_flow_check(flow_cavity_re100_ghia_simple "regression;simple" ${simple_scheme}
                  cavity --re 100 --cells 32 --tolerance 0.02 --dt-factor 12.5)
bubbly_flow_check(flow_taylor_green_order_simple "regression;simple" ${simple_scheme}
                  --set solver.simple_tolerance=1e-7 taylor-green --cells 16 32 64 --dt 0.01 --min-order 1.8)
bubbly_flow_check(flow_rank_independence_simple "mpi;regression;simple" ${simple_scheme}
                  --set solver.simple_tolerance=1e-9 --set solver.momentum_tolerance=1e-12
                  ranks --ranks 1 2 3 4 5 7 --steps 20 --tolerance 1e-6)
bubbly_flow_check(flow_channel_poiseuille_simple "regression;simple" ${simple_scheme}
                  channel --cells 8 16 --tolerance 0.01 --dt-factor 10)
# the momentum equations by GMRES instead of BiCGStab
bubbly_flow_check(flow_channel_poiseuille_simple_gmres "regression;simple" ${simple_scheme}
                  --set "solver.momentum_solver=\"gmres\"" channel --cells 8 16 --tolerance 0.01
                  --dt-factor 10)
bubbly_flow_check(flow_outlet_patch_mass_simple "mpi;regression;simple" ${simple_scheme}
                  outlet-patch --ranks 1 3 --steps 20 --tolerance 1e-8 --imbalance 1e-10)
bubbly_flow_check(flow_restart_simple "mpi;regression;simple" ${simple_scheme} restart --ranks 1 2)
# continuity holds to the outer-iteration tolerance: the porosity step keeps eps_l u to 1e-10
# once the outer iterations are converged to 1e-11 (4e-7 at the default 1e-6)
bubbly_flow_check(flow_variable_liquid_fraction_simple "mpi;regression;simple" ${simple_scheme}
                  --set solver.simple_tolerance=1e-11 porosity --ranks 1 3)
# a run that blows up stops at once, naming the step, the CFL and the cell; the AB2 bound
bubbly_cli_test(flow_cli_diverged
                "the flow diverged at step [0-9]+ .*CFL [0-9.]+ at cell \\([0-9]+, [0-9]+, 0\\) exceeds"
                ${PROJECT_SOURCE_DIR}/cases/cavity/case.toml --set "grid.cells=[32,32,1]"
                --set "domain.hi=[1.0,1.0,0.03125]" --set "boundary.y_hi_velocity=[50.0,0.0,0.0]"
                --set "output.directory=\"diverged\"")
# the same blow-up with the CFL guard out of the way: the NaN reaches the pressure CG, and the
# run still ends with the step and the cell, not a Trilinos exception
bubbly_cli_test(flow_cli_diverged_nonfinite
                "the flow diverged at step [0-9]+ .*a non-finite velocity, CFL inf at cell \\([0-9]+, [0-9]+, 0\\)"
                ${PROJECT_SOURCE_DIR}/cases/cavity/case.toml --set "grid.cells=[32,32,1]"
                --set "domain.hi=[1.0,1.0,0.03125]" --set "boundary.y_hi_velocity=[50.0,0.0,0.0]"
                --set "solver.max_cfl=1e300" --set "output.directory=\"diverged_nonfinite\"")
bubbly_cli_test(flow_cli_ab2_dt "stable for dt \\(nu sum 4/h\\^2 \\+ U sum 2/h\\) <= 1"
                --check ${PROJECT_SOURCE_DIR}/cases/cavity/case.toml --set "grid.cells=[32,32,1]"
                --set "domain.hi=[1.0,1.0,0.03125]" --set "initial.type=\"uniform\""
                --set "initial.velocity=3.0")

# manufactured solution through the solver library (its own executable: it needs MPI_Init)
# the multigrid pressure preconditioner: convergence rate, exact coarsest solve, and the same
# operator bit for bit on 1 and 3 ranks
add_executable(bubbly_multigrid_test unit/test_multigrid.cpp unit/mpi_gtest_main.cpp)
target_link_libraries(bubbly_multigrid_test PRIVATE bubbly_flow_grid GTest::gtest bubbly_warnings)
add_test(NAME flow_multigrid COMMAND bubbly_multigrid_test)
add_test(NAME flow_multigrid_3_ranks
         COMMAND mpirun --oversubscribe -np 3 $<TARGET_FILE:bubbly_multigrid_test>
                 --gtest_filter=Multigrid.SameOperatorOnEveryRankLayout)
set_tests_properties(flow_multigrid PROPERTIES LABELS "unit")
set_tests_properties(flow_multigrid_3_ranks PROPERTIES LABELS "unit;mpi"
                     ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")
add_executable(bubbly_mms_test unit/test_mms.cpp unit/mpi_gtest_main.cpp)
target_link_libraries(bubbly_mms_test PRIVATE bubbly_flow GTest::gtest bubbly_warnings)
add_test(NAME flow_manufactured_variable_porosity COMMAND bubbly_mms_test)
add_test(NAME flow_manufactured_variable_porosity_3_ranks
         COMMAND mpirun --oversubscribe -np 3 $<TARGET_FILE:bubbly_mms_test>)
set_tests_properties(flow_manufactured_variable_porosity PROPERTIES LABELS "regression" TIMEOUT 600)
set_tests_properties(flow_manufactured_variable_porosity_3_ranks PROPERTIES LABELS "mpi;regression" TIMEOUT 600
                     ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")

# --- DSMC (LAMMPS alone): kinetic theory in a periodic box ------------------------------------
function(bubbly_dsmc_check name)
  add_test(NAME ${name}
           COMMAND ${BUBBLY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/dsmc/kinetic_box.py
                   --lmp ${BUBBLY_TEST_LAMMPS} --plugin $<TARGET_FILE:bubblyplugin>
                   --case ${PROJECT_SOURCE_DIR}/cases/kinetic-box/in.kinetic-box ${ARGN})
  set_tests_properties(${name} PROPERTIES LABELS "regression" TIMEOUT 600)
endfunction()
# the impact model (a hard-sphere impact normal, no positions) against kinetic theory
bubbly_dsmc_check(dsmc_enskog_collision_frequency --model impact frequency --phi 0.01 0.05 0.1 0.2 0.3 --report 0.4)
bubbly_dsmc_check(dsmc_haff_cooling --model impact --N 4000 haff --e 0.8 --phi 0.05)
# the same on uneven layouts: pairs across sub-domain boundaries conserve to round-off too
bubbly_dsmc_check(dsmc_enskog_3_ranks --model impact --ranks 3 frequency --phi 0.1 0.3 --report)
# one collision per bubble per step on average: the local collision step of Algorithm 3.1
# splits the step into ~3 f dt sub-steps
bubbly_dsmc_check(dsmc_local_step_2_ranks --model impact --ranks 2 --steps 8 frequency --phi 0.1 0.3 --report --fdt 1.0)
bubbly_dsmc_check(dsmc_haff_cooling_2_ranks --model impact --ranks 2 --N 4000 haff --e 0.8 --phi 0.05)
# the seed's model (Algorithm 3.1, the default): its factor 2 for the approach test gives
# Enskog's rate while positions and velocities are uncorrelated (the first steps of a random
# start, 10^5 bubbles); later the receding pairs its collisions leave lower it (reported, with
# energy and momentum asserted to round-off; doc/fix_dsmc_bubble.md)
bubbly_dsmc_check(dsmc_seed_enskog_initial --N 100000 --steps 2 frequency --phi 0.01 0.1 0.3 --report 0.4)
bubbly_dsmc_check(dsmc_seed_enskog_steady frequency --phi --report 0.01 0.1 0.3)
# its normals are uniform on the approaching hemisphere (2/3 of the hard-sphere dissipation per
# collision): Haff's law with t0 3/2 as long; the 10% bound leaves room for the ~5% lower rate
bubbly_dsmc_check(dsmc_seed_haff_cooling --tolerance 0.10 --N 4000 haff --e 0.8 --phi 0.05)
bubbly_dsmc_check(dsmc_seed_substeps_3_ranks --ranks 3 --steps 8 frequency --phi --report 0.1 0.3 --fdt 1.0)
bubbly_dsmc_check(dsmc_bitwise_across_layouts --steps 200 bitwise --layouts 1 2 3 4)
# the sub-steps and the rate of a box moving at 20 thermal speeds are those of the box at rest
bubbly_dsmc_check(dsmc_seed_galilean --N 20000 --steps 200 galilean)
# positions moved within the step (several rounds at f dt = 1) stay bitwise across layouts
bubbly_dsmc_check(dsmc_seed_bitwise_substeps --steps 12 bitwise --layouts 1 2 3 --fdt 1.0)
bubbly_dsmc_check(dsmc_impact_bitwise_across_layouts --model impact --steps 200 bitwise --layouts 1 3)
bubbly_dsmc_check(dsmc_binary_mixture_santos --model impact mixture --phi 0.1 --x2 0.3)
# nearest-neighbour collisions for St < 1 (Algorithm 3.1 lines 13-14) through the same
# proposals and priorities: still bitwise across layouts (a prime included), momentum to round-off
bubbly_dsmc_check(dsmc_nearest_neighbour_bitwise --steps 200 bitwise --layouts 1 2 3 5 --nn 1.0)
# the seed's nearest-neighbour collisions near process boundaries (§4.4.2), opt-in
bubbly_dsmc_check(dsmc_boundary_nearest --steps 200 boundary-nearest --layouts 2 3)
bubbly_dsmc_check(dsmc_anisotropic_relaxation --steps 1000 relax --aniso 2)
bubbly_dsmc_check(dsmc_binary_mixture_santos_2_ranks --model impact --ranks 2 mixture --phi 0.1 --x2 0.3)
# closed box with hard walls: rate, wall pressure, energy
bubbly_dsmc_check(dsmc_closed_box_walls --model impact --steps 800 walls)
bubbly_dsmc_check(dsmc_closed_box_walls_3_ranks --model impact --ranks 3 --steps 800 walls)
set_tests_properties(dsmc_enskog_3_ranks dsmc_local_step_2_ranks dsmc_haff_cooling_2_ranks dsmc_bitwise_across_layouts
                     dsmc_seed_substeps_3_ranks dsmc_seed_bitwise_substeps dsmc_impact_bitwise_across_layouts
                     dsmc_binary_mixture_santos_2_ranks dsmc_closed_box_walls_3_ranks dsmc_nearest_neighbour_bitwise
                     dsmc_boundary_nearest PROPERTIES LABELS "mpi;regression")

# the single rising bubble, coupled (seed §5.2): terminal velocity, layouts 1:1 and 8:3,
# Euler against RK4, impulse and gas-volume balances
add_test(NAME coupling_single_bubble
         COMMAND ${BUBBLY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/coupling/single_bubble.py
                 --flow $<TARGET_FILE:bubbly-flow> --lmp ${BUBBLY_TEST_LAMMPS}
                 --plugin $<TARGET_FILE:bubblyplugin> --case-dir ${PROJECT_SOURCE_DIR}/cases/single-bubble
                 --steps 250 --layouts 1:1 8:3)
set_tests_properties(coupling_single_bubble PROPERTIES LABELS "mpi;regression" TIMEOUT 1800)
# the liquid is stated once (the case file): a LAMMPS input that restates it differently stops
# both programs at the first run, naming both values
add_test(NAME coupling_failure_liquid_mismatch
         COMMAND ${BUBBLY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/coupling/single_bubble.py --liquid-mismatch
                 --flow $<TARGET_FILE:bubbly-flow> --lmp ${BUBBLY_TEST_LAMMPS}
                 --plugin $<TARGET_FILE:bubblyplugin> --case-dir ${PROJECT_SOURCE_DIR}/cases/single-bubble)
set_tests_properties(coupling_failure_liquid_mismatch PROPERTIES LABELS "mpi;failure" TIMEOUT 120)

# the T1 bubble column, shortened (2.5 s at 10 mm cells: the plume has reached the top and liquid
# flows back in through the slits; without the outlets' backflow guard the run diverges at ~2 s)
# against stored values
add_test(NAME coupling_column_t1_short
         COMMAND ${BUBBLY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/coupling/column.py
                 --flow $<TARGET_FILE:bubbly-flow> --lmp ${BUBBLY_TEST_LAMMPS}
                 --plugin $<TARGET_FILE:bubblyplugin> --case-dir ${PROJECT_SOURCE_DIR}/cases/bubble-column-t1
                 --steps 500)
set_tests_properties(coupling_column_t1_short PROPERTIES LABELS "mpi;regression" TIMEOUT 1800)

# every scaled pilot column starts and runs 5 flow steps through the launcher (P3's 8 mm bubbles
# at 8 mm pitch sit exactly one diameter apart: the sparger must accept them)
foreach(p p1 p2 p3)
  add_test(NAME coupling_pilot_${p}_scaled_starts
           COMMAND ${BUBBLY_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/bubbly run
                   ${PROJECT_SOURCE_DIR}/cases/bubble-column-${p}/scaled --steps 5 --layout 1:1
                   --out ${CMAKE_CURRENT_BINARY_DIR}/pilot-${p}-scaled --no-build --no-post --quiet
                   --flow $<TARGET_FILE:bubbly-flow> --lmp ${BUBBLY_TEST_LAMMPS}
                   --plugin $<TARGET_FILE:bubblyplugin> --set output.every=0)
  set_tests_properties(coupling_pilot_${p}_scaled_starts PROPERTIES LABELS "mpi;regression" TIMEOUT 600
                       ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
endforeach()

# the filling T1 column re-balanced (fix balance rcb, and rcb weighted by the DSMC scopes, every
# 5 flow steps, the coupler re-mapping) against LAMMPS's fixed brick on 1:3: even bubble-steps
# per rank, the same column
add_test(NAME coupling_column_balanced
         COMMAND ${BUBBLY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/coupling/balanced.py
                 --flow $<TARGET_FILE:bubbly-flow> --lmp ${BUBBLY_TEST_LAMMPS}
                 --plugin $<TARGET_FILE:bubblyplugin> --case-dir ${PROJECT_SOURCE_DIR}/cases/bubble-column-t1
                 --steps 150 --layout 1:3 --mode rcb,rcb_scopes)
set_tests_properties(coupling_column_balanced PROPERTIES LABELS "mpi;regression" TIMEOUT 900)

# the coupled checkpoint: flow checkpoint + LAMMPS restart, continued bitwise
add_test(NAME coupling_checkpoint_bitwise
         COMMAND ${BUBBLY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/coupling/checkpoint.py
                 --flow $<TARGET_FILE:bubbly-flow> --lmp ${BUBBLY_TEST_LAMMPS}
                 --plugin $<TARGET_FILE:bubblyplugin> --case-dir ${PROJECT_SOURCE_DIR}/cases/bubble-column-t1
                 --steps 50)
set_tests_properties(coupling_checkpoint_bitwise PROPERTIES LABELS "mpi;regression" TIMEOUT 1800)
# the pair survives SIGKILL of every process at random moments; the continuations end bitwise
add_test(NAME coupling_checkpoint_crash
         COMMAND ${BUBBLY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/coupling/checkpoint_crash.py
                 --flow $<TARGET_FILE:bubbly-flow> --lmp ${BUBBLY_TEST_LAMMPS}
                 --plugin $<TARGET_FILE:bubblyplugin> --case-dir ${PROJECT_SOURCE_DIR}/cases/bubble-column-t1
                 --steps 60 --kills 5)
set_tests_properties(coupling_checkpoint_crash PROPERTIES LABELS "mpi;failure" TIMEOUT 600)

# the shortened T2 column (cases/bubble-column-t2, 10 mm cells, 2 cm/s, 0.8 s, uneven 1:2):
# delivery, gas and momentum balances, and the aerated region's hold-up against the drift flux
add_test(NAME coupling_column_t2_short
         COMMAND ${BUBBLY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/coupling/t2_short.py
                 --flow $<TARGET_FILE:bubbly-flow> --lmp ${BUBBLY_TEST_LAMMPS}
                 --plugin $<TARGET_FILE:bubblyplugin> --case-dir ${PROJECT_SOURCE_DIR}/cases/bubble-column-t2)
set_tests_properties(coupling_column_t2_short PROPERTIES LABELS "mpi;regression" TIMEOUT 900)
# the T2 curve's numbers (holdup_curve.py: window mean and spread, the resumed run's splice,
# delivery over the run and the window) on a run made by hand with closed-form values
add_test(NAME coupling_holdup_curve_report
         COMMAND ${BUBBLY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/coupling/holdup_curve_report.py)
set_tests_properties(coupling_holdup_curve_report PROPERTIES LABELS "unit" TIMEOUT 60)

# the sparger in coupled runs (1:1): the gas inserted equals Q t / V_b within 0.5%, the owed count
# stays within one per nozzle, the last batch overlaps no bubble; T1 (10 mm, 2 s) and a patch of
# 6 x 6 nozzles at T2's pitch and per-nozzle rate at 5 cm/s (cases/sparger-t2, 1 s)
function(bubbly_coupled_sparger_check name case_dir toml steps)
  add_test(NAME ${name}
           COMMAND ${BUBBLY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/coupling/sparger.py
                   --flow $<TARGET_FILE:bubbly-flow> --lmp ${BUBBLY_TEST_LAMMPS}
                   --plugin $<TARGET_FILE:bubblyplugin> --case-dir ${PROJECT_SOURCE_DIR}/cases/${case_dir}
                   --toml ${toml} --steps ${steps} --tolerance 0.005)
  set_tests_properties(${name} PROPERTIES LABELS "mpi;regression" TIMEOUT 600)
endfunction()
bubbly_coupled_sparger_check(coupling_sparger_t1 bubble-column-t1 case-10mm.toml 400)
bubbly_coupled_sparger_check(coupling_sparger_t2_rate sparger-t2 case.toml 200)

# a homogeneous swarm on periodic sides: the slip against the swarm drag balance at two gas
# fractions, the same rows on two layouts
add_test(NAME coupling_periodic_swarm
         COMMAND ${BUBBLY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/coupling/periodic_swarm.py
                 --flow $<TARGET_FILE:bubbly-flow> --lmp ${BUBBLY_TEST_LAMMPS}
                 --plugin $<TARGET_FILE:bubblyplugin> --case-dir ${PROJECT_SOURCE_DIR}/cases/periodic-swarm)
set_tests_properties(coupling_periodic_swarm PROPERTIES LABELS "mpi;regression" TIMEOUT 900)

# a new bubble's gas growing onto the grid (fix bubble/couple grow): the swarm's step-to-step
# alternation at a 2.5 ms flow step falls below a third, the growing gas accounted, delivery kept
add_test(NAME coupling_swarm_grow
         COMMAND ${BUBBLY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/coupling/swarm_grow.py
                 --flow $<TARGET_FILE:bubbly-flow> --lmp ${BUBBLY_TEST_LAMMPS}
                 --plugin $<TARGET_FILE:bubblyplugin> --case-dir ${PROJECT_SOURCE_DIR}/cases/periodic-swarm)
set_tests_properties(coupling_swarm_grow PROPERTIES LABELS "mpi;regression" TIMEOUT 900)

# the gas flux in the liquid's continuity: a dense swarm (0.3 warm) grows the lagged period-two
# mode until the flow stops, and runs with [coupling] gas_flux = "implicit", gas accounted, the
# flow's layout changing nothing
add_test(NAME coupling_dense_swarm_gas_flux
         COMMAND ${BUBBLY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/coupling/dense_swarm.py
                 --flow $<TARGET_FILE:bubbly-flow> --lmp ${BUBBLY_TEST_LAMMPS}
                 --plugin $<TARGET_FILE:bubblyplugin> --case-dir ${PROJECT_SOURCE_DIR}/cases/periodic-swarm)
set_tests_properties(coupling_dense_swarm_gas_flux PROPERTIES LABELS "mpi;regression" TIMEOUT 900)

# the column generator: the seed's columns (T1, T2, P1-P3) are what it writes, their numbers are
# the seed's tables, bad arguments are named, and a small generated column runs and delivers its gas
add_test(NAME coupling_new_column
         COMMAND ${BUBBLY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/coupling/new_column.py
                 --flow $<TARGET_FILE:bubbly-flow> --root ${PROJECT_SOURCE_DIR}
                 --lmp ${BUBBLY_TEST_LAMMPS} --plugin $<TARGET_FILE:bubblyplugin>)
set_tests_properties(coupling_new_column PROPERTIES LABELS "mpi;regression" TIMEOUT 300)

# the sparger: flow rate, residence, gas balance, unique ids, no overlap, bitwise across layouts
function(bubbly_sparger_check name)
  add_test(NAME ${name}
           COMMAND ${BUBBLY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/dsmc/sparger.py
                   --lmp ${BUBBLY_TEST_LAMMPS} --plugin $<TARGET_FILE:bubblyplugin>
                   --case ${PROJECT_SOURCE_DIR}/cases/sparger/in.sparger --layouts 1 3 ${ARGN})
  set_tests_properties(${name} PROPERTIES LABELS "mpi;regression" TIMEOUT 600)
endfunction()
bubbly_sparger_check(sparger_flow_rate_and_layouts --steps 1600)
# released at the 0.237 m/s terminal velocity, where one candidate per nozzle delivered 83%:
# the T1 rate (67 bubbles/s per nozzle) and the T2 pitch and rate at 5 cm/s (95 per nozzle)
# deliver Q t / V_b within 0.5%, never owing more than one bubble per nozzle
bubbly_sparger_check(sparger_t1_terminal_velocity --steps 2500 --rise 0.237 --every 5 --delivery 0.005)
bubbly_sparger_check(sparger_t2_rate --steps 2500 --rise 0.237 --every 5 --delivery 0.005
                     --vs 0.05 --n 6 --pitch 0.008 --side 0.048)
# the T2 pitch at 4 cm/s in a swarm rising at 0.13 m/s, as the coupled column's at 28 % gas: the
# release zone must hold 0.04 / 0.13 = 31 % gas, where the strict sparger fell 3.5 % short in 3 s;
# 128 candidates and an overlap of at most 5 % of the contact distance (the deepest the
# collisions leave in that column's bulk) deliver it, none closer than 0.95 d
bubbly_sparger_check(sparger_dense_swarm --steps 3000 --rise 0.13 --every 5 --delivery 0.005
                     --vs 0.04 --n 6 --pitch 0.008 --side 0.048 --tries 128 --overlap 0.05)
# 5 cm/s over a swarm rising at 0.107 m/s (47 % over the nozzles), where 128 candidates and a 5 %
# overlap leave 15 % of the gas owed in 5 s: with push 2 the nozzles owe at most two each and the
# gas goes in within 0.5 %; the closest pair is the deepest push the fix reports
bubbly_sparger_check(sparger_push_jammed --steps 5000 --rise 0.107 --every 5 --delivery 0.005
                     --vs 0.05 --n 6 --pitch 0.008 --side 0.048 --tries 128 --overlap 0.05 --push 2)

# the bubble's integrators against a stiff drag: 20 m/s sideways at a 0.5 ms step, where explicit
# Euler runs away and the implicit drag relaxes to the terminal velocity
add_test(NAME forces_implicit_drag
         COMMAND ${BUBBLY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/forces/implicit_drag.py
                 --lmp ${BUBBLY_TEST_LAMMPS} --plugin $<TARGET_FILE:bubblyplugin>
                 --case ${PROJECT_SOURCE_DIR}/cases/single-bubble/in.quiescent)
set_tests_properties(forces_implicit_drag PROPERTIES LABELS "regression" TIMEOUT 300)

# bad LAMMPS input for the DSMC styles: a LAMMPS error naming the argument
function(bubbly_lammps_error name regex body)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/${name}.in.tmpl
       "plugin load $<TARGET_FILE:bubblyplugin>\nunits si\natom_style sphere\n"
       "region b block 0 0.1 0 0.1 0 0.1\ncreate_box 1 b\ncreate_atoms 1 random 20 1 NULL\n"
       "set type 1 diameter 0.004\nset type 1 density 1.2\n${body}\nrun 1\n")
  file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/${name}.in INPUT ${CMAKE_CURRENT_BINARY_DIR}/${name}.in.tmpl)
  add_test(NAME ${name}
           COMMAND ${CMAKE_COMMAND} "-DREGEX=${regex}" -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_failure.cmake
                   -- ${BUBBLY_TEST_LAMMPS} -in ${CMAKE_CURRENT_BINARY_DIR}/${name}.in -log none)
  set_tests_properties(${name} PROPERTIES LABELS "unit;failure" TIMEOUT 60)
endfunction()
bubbly_lammps_error(dsmc_error_no_pair_style "Fix dsmc/bubble requires pair_style dsmc/bubble"
                    "pair_style zero 0.01\npair_coeff * *\nfix d all dsmc/bubble seed 1")
bubbly_lammps_error(dsmc_error_scope_below_diameter "searching scope Rs = 0.003 is below the largest bubble diameter 0.004"
                    "pair_style dsmc/bubble 0.003\npair_coeff * * 1.0\nfix d all dsmc/bubble seed 1")
bubbly_lammps_error(dsmc_error_local_step_out_of_range "local_step 2: must be in .0, 1."
                    "pair_style dsmc/bubble 0.012\npair_coeff * * 1.0\nfix d all dsmc/bubble seed 1 local_step 2")
bubbly_lammps_error(wall_error_periodic_face "face zhi is periodic; a wall needs a non-periodic boundary"
                    "fix w all bubble/wall zhi")
bubbly_lammps_error(wall_error_unknown_face "face 'top': expected fix ID group bubble/wall FACE"
                    "fix w all bubble/wall top")
bubbly_lammps_error(forces_error_swarm_choice "swarm maybe: use yes, local or no"
                    "fix f all bubble/forces liquid_density 1000 viscosity 1e-3 surface_tension 0.07 gravity 0 0 -9.81 swarm maybe")
bubbly_lammps_error(inject_error_pitch_below_diameter "the pitch 0.003 is below the bubble diameter 0.004"
                    "fix s all bubble/inject diameter 0.004 density 1 square 3 0.003 0.05 0.05 0.01 flow 1e-6")
bubbly_lammps_error(inject_error_ghost_cutoff "r \\+ r_max \\+ skin = 0.005 m of the point, but the ghost cut-off .* is 0.002 m: use comm_modify cutoff 0.005"
                    "pair_style zero 0.001\npair_coeff * *\nneighbor 0.001 bin\nfix s all bubble/inject diameter 0.004 density 1 square 2 0.01 0.05 0.05 0.01 flow 1e-6")
bubbly_lammps_error(inject_error_column_outside "the column 0.2 m of nozzle 1 .* reaches outside the box"
                    "change_box all boundary f f f\nfix s all bubble/inject diameter 0.004 density 1 square 1 0 0.05 0.05 0.01 flow 1e-6 column 0.2")
bubbly_lammps_error(inject_error_tries "tries 0: must be >= 1"
                    "fix s all bubble/inject diameter 0.004 density 1 square 1 0 0.05 0.05 0.01 flow 1e-6 tries 0")
bubbly_lammps_error(inject_error_overlap "Illegal fix bubble/inject overlap 1: must lie in .0, 1.: the largest overlap"
                    "fix s all bubble/inject diameter 0.004 density 1 square 1 0 0.05 0.05 0.01 flow 1e-6 overlap 1")
bubbly_lammps_error(inject_error_nozzle_outside "nozzle 1 at .0.2, 0.05, 0.01. is outside the box"
                    "fix s all bubble/inject diameter 0.004 density 1 square 1 0 0.2 0.05 0.01 flow 1e-6")
bubbly_lammps_error(inject_error_missing_flow "one of flow or superficial are needed"
                    "fix s all bubble/inject diameter 0.004 density 1 square 1 0 0.05 0.05 0.01")
bubbly_lammps_error(dsmc_error_boundary_nearest_value "boundary_nearest maybe: use yes or no"
                    "pair_style dsmc/bubble 0.012\npair_coeff * * 1.0\nfix d all dsmc/bubble seed 1 boundary_nearest maybe")
bubbly_lammps_error(dsmc_error_nearest_neighbour_values "nearest_neighbour 0 1e-3: the liquid response time and viscosity must be > 0"
                    "pair_style dsmc/bubble 0.012\npair_coeff * * 1.0\nfix d all dsmc/bubble seed 1 nearest_neighbour 0 1e-3")
bubbly_lammps_error(dsmc_error_restitution_out_of_range "restitution 1.5: must lie in .0, 1."
                    "pair_style dsmc/bubble 0.012\npair_coeff * * 1.5\nfix d all dsmc/bubble seed 1")

# impinging particle streams (seed §5.1, Table 3, I2 scaled to 19 000 particles/s per nozzle):
# collisions over time on 1, 2, 3, 4 and 6 ranks (uneven grids) within their statistical error,
# and bitwise identical; the momentum error per process boundary (Table 4) on 5 ranks
function(bubbly_streams_check name)
  add_test(NAME ${name}
           COMMAND ${BUBBLY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/dsmc/streams.py
                   --lmp ${BUBBLY_TEST_LAMMPS} --plugin $<TARGET_FILE:bubblyplugin>
                   --case ${PROJECT_SOURCE_DIR}/cases/impinging-streams/in.streams ${ARGN})
  set_tests_properties(${name} PROPERTIES LABELS "mpi;regression" TIMEOUT 300)
endfunction()
bubbly_streams_check(dsmc_streams_layouts --steps 3000 layouts --layouts 1 2x1x1 1x3x1 2x2x1 3x1x2 --bitwise --seeds 7 11)
bubbly_streams_check(dsmc_streams_boundary_momentum_5_ranks --steps 4000 boundary --ranks 5 --grid 5x1x1 --tolerance 1e-10)
bubbly_streams_check(dsmc_streams_boundary_momentum_5_ranks_default_grid --steps 3000 boundary --ranks 5 --tolerance 1e-10)
# comm_style tiled, rebalanced by rcb during the run: diagonal neighbours as in the seed's Fig. 7
bubbly_streams_check(dsmc_streams_boundary_momentum_5_ranks_tiled --steps 3000 boundary --ranks 5 --tiled --tolerance 1e-10)
bubbly_streams_check(dsmc_streams_layouts_tiled --steps 3000 layouts --layouts 1 5t --bitwise)
# write_restart / read_restart in a fresh process continue exactly, with bubble/inject and bubble/wall
bubbly_streams_check(dsmc_streams_restart_2_ranks --steps 1500 restart --ranks 2)

# a silent peer with the default watchdog: an input without fix bubble/couple ends the job in
# seconds; a SIGSTOP'd rank of either program within the adaptive watchdog's 60 s floor
add_test(NAME coupling_failure_silent_peer
         COMMAND ${BUBBLY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/coupling/silent_peer.py
                 --flow $<TARGET_FILE:bubbly-flow> --lmp ${BUBBLY_TEST_LAMMPS}
                 --plugin $<TARGET_FILE:bubblyplugin> --case-dir ${PROJECT_SOURCE_DIR}/cases/bubble-column-t1)
set_tests_properties(coupling_failure_silent_peer PROPERTIES LABELS "mpi;failure" TIMEOUT 600)

# input fuzzing: generated malformed case files, plugin argument lists and coupled knobs each end
# with a clear error, non-zero, within seconds; --check agrees with the run
add_test(NAME fuzz_inputs
         COMMAND ${BUBBLY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_inputs.py
                 --flow $<TARGET_FILE:bubbly-flow> --lmp ${BUBBLY_TEST_LAMMPS}
                 --plugin $<TARGET_FILE:bubblyplugin> --root ${PROJECT_SOURCE_DIR})
set_tests_properties(fuzz_inputs PROPERTIES LABELS "mpi;failure" TIMEOUT 900)
