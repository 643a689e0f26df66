#!/usr/bin/env bash
# Writes an OpenFOAM icoFoam case of the 3D lid-driven cavity (unit cube, lid u = 1 at y = 1,
# nu = 1e-3, so Re = 1000) with N^3 cells, STEPS steps of DT, GAMG for the pressure.
# With NZ = 1 the cavity is 2D (N x N x 1 cells, one cell deep, front and back "empty") and the
# last step is written in ASCII (bench/cavity_accuracy.sh reads it); so it is with WRITE = ascii
# (bench/cavity3d_accuracy.sh).
# Usage: bench/icofoam_case.sh DIR N DT STEPS RANKS [NZ [WRITE]]
set -euo pipefail
dir="$1" n="$2" dt="$3" steps="$4" ranks="$5" nz="${6:-$2}"
depth=1 walls="(0 4 7 3) (2 6 5 1) (1 5 4 0) (0 3 2 1) (4 5 6 7)" sides="" write="writeInterval 100000; writeFormat binary"
if [ "$nz" = 1 ]; then
  depth=$(python3 -c "print(1.0 / $n)")
  walls="(0 4 7 3) (2 6 5 1) (1 5 4 0)"
  sides="frontAndBack { type empty; faces ((0 3 2 1) (4 5 6 7)); }"
  write="writeInterval $steps; writeFormat ascii"
fi
[ "${7:-}" != ascii ] || write="writeInterval $steps; writeFormat ascii"
mkdir -p "$dir/system" "$dir/constant" "$dir/0"
header() { printf 'FoamFile { version 2.0; format ascii; class %s; object %s; }\n' "$1" "$2"; }
{
  header dictionary blockMeshDict
  cat <<EOT
convertToMeters 1;
vertices ((0 0 0) (1 0 0) (1 1 0) (0 1 0) (0 0 $depth) (1 0 $depth) (1 1 $depth) (0 1 $depth));
blocks (hex (0 1 2 3 4 5 6 7) ($n $n $nz) simpleGrading (1 1 1));
boundary
(
  movingWall { type wall; faces ((3 7 6 2)); }
  fixedWalls { type wall; faces ($walls); }
  $sides
);
EOT
} >"$dir/system/blockMeshDict"
{
  header dictionary controlDict
  cat <<EOT
application icoFoam; startFrom startTime; startTime 0; stopAt endTime;
endTime $(python3 -c "print($dt * $steps)"); deltaT $dt; writeControl timeStep;
$write; purgeWrite 0; writePrecision 10;
writeCompression off; timeFormat general; timePrecision 8; runTimeModifiable false;
EOT
} >"$dir/system/controlDict"
{
  header dictionary fvSchemes
  cat <<'EOT'
ddtSchemes { default Euler; }
gradSchemes { default Gauss linear; }
divSchemes { default none; div(phi,U) Gauss linear; }
laplacianSchemes { default Gauss linear orthogonal; }
interpolationSchemes { default linear; }
snGradSchemes { default orthogonal; }
EOT
} >"$dir/system/fvSchemes"
{
  header dictionary fvSolution
  cat <<'EOT'
solvers
{
  p { solver GAMG; smoother GaussSeidel; tolerance 1e-06; relTol 0.05; }
  pFinal { $p; relTol 0; }
  U { solver smoothSolver; smoother symGaussSeidel; tolerance 1e-05; relTol 0; }
}
PISO { nCorrectors 2; nNonOrthogonalCorrectors 0; pRefCell 0; pRefValue 0; }
EOT
} >"$dir/system/fvSolution"
{
  header dictionary decomposeParDict
  # Debian's OpenFOAM has no scotch here; a simple split along x for 2 ranks
  echo "numberOfSubdomains $ranks; method simple; coeffs { n ($ranks 1 1); }"
} >"$dir/system/decomposeParDict"
{
  header dictionary transportProperties
  echo "nu 1e-3;"
} >"$dir/constant/transportProperties"
{
  header volVectorField U
  cat <<'EOT'
dimensions [0 1 -1 0 0 0 0]; internalField uniform (0 0 0);
boundaryField { movingWall { type fixedValue; value uniform (1 0 0); } fixedWalls { type noSlip; }
                frontAndBack { type empty; } }
EOT
} >"$dir/0/U"
{
  header volScalarField p
  cat <<'EOT'
dimensions [0 2 -2 0 0 0 0]; internalField uniform 0;
boundaryField { movingWall { type zeroGradient; } fixedWalls { type zeroGradient; }
                frontAndBack { type empty; } }
EOT
} >"$dir/0/p"
