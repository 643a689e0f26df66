"""bubbly new-column: writes a square bubble-column case (the seed's §5.3 set-up, Table 7) --
case.toml for bubbly-flow and in.column for LAMMPS -- that `bubbly run DIR` runs.

The column: L x D x H of water (z up), no-slip side walls and bottom, a free-slip top (the free
surface), and the seed's slits: a pressure outlet at the top of every side wall, a third of the
wall wide and K cells high (K = 1 for T1, 2 for T2), placed on whole cells. N x N nozzles at a
pitch dp centred on the bottom release bubbles of diameter Db at a superficial gas velocity vb
over the cross-section. Everything else follows from these and the grid, by the rules below
(each reproduces the T1 case the seed ran, cases/bubble-column-t1):

  flow step         dt_flow = 0.5 s/m x the smallest cell size (5 mm: 2.5 ms; CFL ~ 0.5 at
                    1 m/s), N_i = 10 bubble steps in it (half of both for a dense column, below)
  coupling halo     the filter half-width 1.5 x the largest spacing in whole smallest cells
  output            fields every 1 s, averages from a quarter of the run, checkpoints every 5 s
  release           at 1.5 Db above the bottom, at the bubble's terminal velocity in still water
                    (Tomiyama's pure-water drag, the closure of fix bubble/forces), in a column
                    of 4 Db above each nozzle spread over a disc of half the pitch
  removal           bubbles whose centre is within 2.5 Db of the free surface
  slits             K cells high: the smallest K >= 1 for which the liquid the gas displaces
                    while the column fills (the whole gas flow out through the four slits)
                    crosses a slit at no more than a quarter of a cell per flow step; --slit-cells
                    states K instead (T1: 1 at either grid; P2 at 5 mm and 2.5 ms: 2, where one cell
                    let the outflow reach CFL 0.5 and P2 diverge at its slits)
  DSMC              searching scope 3 Db, Verlet shell Db (seed §3.3)
  dense column      a sparger over at least half of the bottom at a drift-flux hold-up of
                    DENSE_HOLDUP or more (T2 from 3.5 cm/s) takes the settings T2's dense points
                    ran with (cases/bubble-column-t2/README.md): half the flow step, the bubble
                    step kept (unless --dt or --substeps say otherwise: at 4 cm/s the 10 mm case's
                    5 ms step let the start-up circulation reach CFL 1 at 3.4 s), the dense sparger
                    (in.column's tries 128 and overlap 0.05, 0.2 from DEEP_OVERLAP_HOLDUP (40 %): the
                    strict sparger owed 2.4 % of the gas at 4 cm/s, 5 cm/s needed the deeper
                    overlap), the drag implicit (integrator implicit: explicit Euler's drag ran away
                    twice at 4 cm/s) and the gas flux below
  gas flux          [coupling] gas_flux = "implicit" where a sparger over the whole bottom
                    (at least half of it) aerates the column to a drift-flux hold-up
                    (scripts/drift_flux.py) of DENSE_HOLDUP or more, else the default "lagged"
                    (seed eq. 3 as written; docs/case-file.md, "Coupled runs"). Measured: the
                    periodic swarm is stable lagged at 3 cm/s (estimate 21 %, 18.7 % run) and
                    diverges at 4 cm/s (estimate 33 %, 24 % when it diverged; 27 % implicit); T2's dense points (3.5 cm/s and up, 27 %)
                    run implicit. A plume over part of the bottom stays lagged: the scaled P1
                    (eps_s = 0.5, up to 0.52 in its densest cells) ran 2.5 s lagged with its rise
                    alternating by 1.2 % (cases/bubble-column-p1/README.md)
  plume warning     a sparger on part of the bottom carries the gas through a plume: the gas
                    flux over the sparger j_s = vb L D / A_s gives a gas fraction there of
                    eps_s = min(0.5, j_s / release), and the liquid in the plume can reach
                    u_p ~ sqrt(g eps_s z) over a rise z = min(H, 5 sparger widths) (a guess:
                    a plume stops accelerating once it has entrained the liquid around it);
                    the generator warns when u_p dt_flow / h > 0.5. One measured point: the
                    scaled P1 (eps_s = 0.5, z = 0.45 m, u_p ~ 1.5 m/s) ran at CFL 0.40 at
                    dt_flow = 2.5 ms and 10 mm, and diverged at CFL 1.17 at 5 ms
"""
import math
import os
import re
import textwrap

# water at 20 C and air, as the seed's Table 6 (stated here once for the generated cases)
WATER_DENSITY = 1000.0
WATER_VISCOSITY = 1.002e-3
SURFACE_TENSION = 72.86e-3
GRAVITY = 9.81
GAS_DENSITY = 1.0


def num(x):
    """x rounded to 12 significant digits, in Python's shortest form (0.15, 1000.0, 6.25e-05)"""
    return repr(float("%.12g" % x))


def txt(x):
    """x for prose: 4, 0.49, 16"""
    return "%.12g" % x


def line(assignment, comment=None):
    """a TOML line with its comment in column 31, as the hand-written cases have it"""
    return assignment if comment is None else "%-29s # %s" % (assignment, comment)


def wrapped(text, width=100):
    """comment lines of at most width characters"""
    return textwrap.wrap(text, width - 2, initial_indent="# ", subsequent_indent="# ",
                         break_on_hyphens=False)


def terminal_velocity(d, holdup=0.0):
    """slip velocity of a bubble of diameter d in water: buoyancy against Tomiyama's pure-water
    drag, C_D = max(min(16/Re (1 + 0.15 Re^0.687), 48/Re), 8/3 Eo/(Eo + 4)), by bisection (the
    drag grows with the velocity). In a homogeneous swarm of gas fraction `holdup` the liquid's
    pressure gradient is the mixture's weight, (1 - holdup) rho_l g, and the drag carries
    Roghair et al.'s swarm factor (1 - holdup)(1 + 18 holdup / Eo) (seed Table 2); holdup = 0 is
    a lone bubble in still water"""
    eo = (WATER_DENSITY - GAS_DENSITY) * GRAVITY * d * d / SURFACE_TENSION
    swarm = (1 - holdup) * (1 + 18 * holdup / eo)

    def excess(u):
        re_ = WATER_DENSITY * u * d / WATER_VISCOSITY
        cd = max(min(16 / re_ * (1 + 0.15 * re_ ** 0.687), 48 / re_), 8 / 3 * eo / (eo + 4)) * swarm
        drag = 0.5 * cd * WATER_DENSITY * u * u * math.pi * d * d / 4
        return ((1 - holdup) * WATER_DENSITY - GAS_DENSITY) * GRAVITY * math.pi * d ** 3 / 6 - drag

    lo, hi = 1e-6, 10.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if excess(mid) > 0 else (lo, mid)
    return 0.5 * (lo + hi)


def triple(text, what, kind=float):
    parts = re.split(r"[xX]", text)
    if len(parts) != 3:
        raise ValueError("%s %s: expected AxBxC, e.g. 0.15x0.15x0.45" % (what, text))
    try:
        values = [kind(p) for p in parts]
    except ValueError:
        raise ValueError("%s %s: expected three numbers joined by x" % (what, text))
    if min(values) <= 0:
        raise ValueError("%s %s: every entry must be > 0" % (what, text))
    return values


# the drift-flux hold-up from which a column over a full sparger takes the gas flux implicitly
# (the docstring's gas-flux rule)
DENSE_HOLDUP = 0.25


def dense_gas_flux(diameter, superficial, sparger_share):
    """the gas-flux rule: (implicit?, the drift-flux hold-up or None above its range)"""
    from drift_flux import holdup
    if sparger_share < 0.5:
        return False, None
    try:
        eps = holdup(superficial, diameter)
    except ValueError:  # above the homogeneous range of the estimate (eps > 0.5)
        return True, None
    return eps >= DENSE_HOLDUP, eps


# the drift-flux hold-up from which a dense column's sparger may overlap a bubble by 20 % of the
# contact distance rather than 5 % (T2 at 5 cm/s: a swarm of 0.107 m/s over the nozzles)
DEEP_OVERLAP_HOLDUP = 0.4


def dense_sparger(dense, dense_eps):
    """in.column's sparger and drag for a column of the rule: (tries, overlap, integrator)"""
    if not dense:
        return 32, 0.0, "euler"
    return 128, (0.2 if dense_eps is None or dense_eps >= DEEP_OVERLAP_HOLDUP else 0.05), "implicit"


def plan(size, cells, nozzles, pitch, diameter, superficial, time=20.0, dt=None, substeps=None,
         slit_cells=None, periodic_sides=False):
    """the column's numbers, checked; raises ValueError naming the option"""
    L, D, H = size
    h = [L / cells[0], D / cells[1], H / cells[2]]
    for n, c in zip("xyz", cells):
        if c < 3:
            raise ValueError("--cells: %d cells along %s; a column needs at least 3" % (c, n))
    # cells need not be cubes: the rules use the smallest and the largest spacing
    hmin, hmax = min(h), max(h)
    if diameter <= 0 or pitch <= 0 or superficial <= 0:
        raise ValueError("--bubble-diameter, --pitch and --superficial must be > 0")
    if pitch < diameter:
        raise ValueError("--pitch %s m is below the bubble diameter %s m" % (txt(pitch), txt(diameter)))
    # every nozzle a bubble radius off the walls (fix bubble/inject's rule)
    span = (nozzles - 1) * pitch + diameter
    if span > min(L, D) * (1 + 1e-12):
        raise ValueError("--nozzles %dx%d at --pitch %s m spans %s m with the bubbles, wider than the "
                         "column (%s m)" % (nozzles, nozzles, txt(pitch), txt(span), txt(min(L, D))))
    # the sparger's share of the bottom and the dense-column rule (the docstring)
    sparger_area = ((nozzles - 1) * pitch + pitch) ** 2
    implicit_flux, dense_eps = dense_gas_flux(diameter, superficial,
                                              1.0 if periodic_sides else sparger_area / (L * D))
    dense = implicit_flux
    # a dense column: half the flow step, the bubble step kept
    dt_default = (0.25 if dense else 0.5) * hmin
    if substeps is None:
        substeps = 5 if dense and dt is None else 10
    dt = dt if dt is not None else dt_default
    steps = int(round(time / dt))
    if steps < 1 or abs(steps * dt - time) > 1e-9 * time:
        raise ValueError("--time %s s is not a whole number of flow steps of %s s" % (txt(time), txt(dt)))
    per_second = int(round(1.0 / dt))
    halo = max(2, math.ceil(1.5 * hmax / hmin - 1e-9))
    # a third of each wall on whole cells, centred
    def third(n):
        lo = round(n / 3)
        return lo, n - lo
    slit = {}
    for axis, n, spacing in (("x", cells[0], h[0]), ("y", cells[1], h[1])):
        a, b = third(n)
        slit[axis] = (a * spacing, b * spacing)
    # the outflow through the slits while the column fills: the whole gas flow v_s L D through
    # two slits along x and two along y, K cells high; its CFL number at K = 1
    slit_width = 2 * (slit["x"][1] - slit["x"][0]) + 2 * (slit["y"][1] - slit["y"][0])
    slit_cfl_1 = superficial * L * D / (slit_width * h[2]) * dt / hmin
    if slit_cells is None:
        slit_cells = max(1, math.ceil(slit_cfl_1 / 0.25 - 1e-9))
    if not periodic_sides and (slit_cells < 1 or slit_cells > cells[2] // 3):
        raise ValueError("--slit-cells %d: between 1 and a third of the %d cells in z" % (slit_cells, cells[2]))
    # the plume over a sparger on part of the bottom (the docstring's plume warning)
    eps_s = min(0.5, superficial * L * D / sparger_area / terminal_velocity(diameter))
    rise = min(H, 5 * math.sqrt(sparger_area))
    plume = math.sqrt(GRAVITY * eps_s * rise) if not periodic_sides and sparger_area < 0.5 * L * D else 0.0
    tries, overlap, integrator = dense_sparger(dense, dense_eps)
    return dict(plume=plume, plume_cfl=plume * dt / hmin, implicit_flux=implicit_flux, dense_eps=dense_eps,
                dense=dense, tries=tries, overlap=overlap, integrator=integrator,
                periodic=periodic_sides, L=L, D=D, H=H, cells=cells, h=h, dt=dt, substeps=substeps, steps=steps, time=time,
                every=per_second, average_from=time / 4, checkpoint_every=5 * per_second, halo=halo,
                filter=1.5 * hmax, slit=slit, slit_z=H - slit_cells * h[2], slit_cells=slit_cells,
                slit_cfl=slit_cfl_1 / slit_cells,
                nozzles=nozzles, pitch=pitch, d=diameter, vs=superficial,
                release=round(terminal_velocity(diameter), 3), z0=1.5 * diameter, column=4 * diameter,
                jitter=pitch / 2, remove_above=H - 2.5 * diameter, scope=3 * diameter, shell=diameter)


def slits(w, p):
    """the free surface and the seed's four slits (§5.3)"""
    w(line('z_hi = "slip"', "free surface"))
    w("")
    w("# The seed's slits: a pressure outlet %s high and a third of the width long at the top of"
      % ("one cell" if p["slit_cells"] == 1 else "%d cells" % p["slit_cells"]))
    w("# every side wall, through which the liquid the entering and leaving gas displaces flows out and")
    w("# back (seed §5.3). Liquid coming back in through an outlet brings no momentum of its own (the")
    w("# backflow guard of flow/src/grid/boundary.cpp); without it the inflow at a slit grew without bound")
    w("# once the plume reached the top.")
    for face, axis in (("x_lo", "y"), ("x_hi", "y"), ("y_lo", "x"), ("y_hi", "x")):
        a, b = p["slit"][axis]
        w("[[outlet]]")
        w('face = "%s"' % face)
        w("lo = [%s, %s]" % (num(a), num(p["slit_z"])))
        w("hi = [%s, %s]" % (num(b), num(p["H"])))
        w("pressure = 0.0")
        w("")


def case_toml(p, title, command, post, run):
    t = []
    w = t.append
    h = p["h"]
    cells = "%s mm cells" % txt(1e3 * h[0]) if max(h) - min(h) <= 1e-9 * max(h) else "cells of %s x %s x %s mm" % tuple(
        txt(1e3 * x) for x in h)
    sides = ("periodic sides (x and y), a no-slip bottom and a pressure outlet over the top: a "
             "homogeneous swarm, no walls around it" if p["periodic"] else
             "no-slip walls at the sides and the bottom, a free-slip top (the free surface), and the "
             "seed's slits (pressure outlets %s high near the top of every side wall, seed §5.3)"
             % ("one cell" if p["slit_cells"] == 1 else "%d cells" % p["slit_cells"]))
    t += wrapped("bubbly-flow case: %s at %s. %s x %s x %s m (x, y, z; z up), %d x %d x %d cells, water, "
                 "%s." % (title, cells, txt(p["L"]), txt(p["D"]), txt(p["H"]), *p["cells"], sides))
    t += wrapped("LAMMPS side: in.column (%d x %d nozzles %s mm apart, %s mm bubbles, %s cm/s)."
                 % (p["nozzles"], p["nozzles"], txt(1e3 * p["pitch"]), txt(1e3 * p["d"]), txt(1e2 * p["vs"])))
    t += wrapped("Run: %s" % run)
    t += wrapped("Made by: %s" % command)
    w("")
    w("[domain]")
    w("lo = [0.0, 0.0, 0.0]")
    w("hi = [%s, %s, %s]" % (num(p["L"]), num(p["D"]), num(p["H"])))
    w("")
    w("[grid]")
    w("cells = [%d, %d, %d]" % tuple(p["cells"]))
    w("")
    w("[time]")
    w(line("dt = %s" % num(p["dt"]), "flow step; the bubbles take %d steps of %s s in it"
           % (p["substeps"], txt(p["dt"] / p["substeps"]))))
    w(line("steps = %d" % p["steps"], "%s s" % txt(p["time"])))
    w("")
    w("[fluid]")
    w("density = %s" % num(WATER_DENSITY))
    w("viscosity = %s" % num(WATER_VISCOSITY))
    w("gravity = [0.0, 0.0, %s]" % num(-GRAVITY))
    w("")
    w("[solver]")
    w("pressure_tolerance = 1.0e-8")
    w('les = "vreman"')
    w("")
    w("[boundary]")
    if p["periodic"]:
        for face in ("x_lo", "x_hi", "y_lo", "y_hi"):
            w('%s = "periodic"' % face)
        w(line('z_hi = "outlet"', "the liquid the gas displaces leaves and comes back here"))
        w("")
    else:
        slits(w, p)
    w("[output]")
    w('directory = "out"')
    w(line("every = %d" % p["every"], "fields every 1 s"))
    w(line("average_from = %s" % num(p["average_from"]), "time averages from %s s" % txt(p["average_from"])))
    w("checkpoint_every = %d" % p["checkpoint_every"])
    w("progress_every = 100")
    w("")
    w("[launch]")
    w('lammps = "in.column"')
    w('post = "%s"' % post)
    w("")
    w("[coupling]")
    w("substeps = %d" % p["substeps"])
    w(line("halo = %d" % p["halo"], "the filter half-width (%s mm) fits in %d cells" % (txt(1e3 * p["filter"]), p["halo"])))
    if p["implicit_flux"]:
        w("# a dense column (%s): the gas flux taken implicitly, where the lagged one"
          % ("drift-flux hold-up %s %%" % txt(round(100 * p["dense_eps"], 1)) if p["dense_eps"] is not None
             else "above the drift-flux estimate's range"))
        w("# alternates and diverges (scripts/bubbly_column.py, the gas-flux rule)")
        w('gas_flux = "implicit"')
    return "\n".join(t) + "\n"


# a bubble's work per step (forces, filter, DSMC) is ~1.17 us plus ~0.033 us per partner in its
# scope list (Rs + shell), fitted over the ranks of bench/balance.sh (B = 4, 8, 16, every
# partition): 1 + n_Rs / 15 with n_Rs the bubbles within Rs (the list holds (4/3)^3 = 2.4 x them)
SCOPE_WEIGHT = 15


def warm_basis():
    """the warm start's 4 x 4 rows of a lattice cell 4a x 4a x a: row (i, j) at height
    ((5 (4 i + j)) mod 16) / 16 a, so that neighbouring rows differ in height by several
    sixteenths and the 16 heights are all taken (LAMMPS lattice custom basis, fractions)"""
    return " ".join("basis %s %s %s" % (num((i + 0.5) / 4), num((j + 0.5) / 4), num(((5 * (4 * i + j)) % 16) / 16))
                    for i in range(4) for j in range(4))


def in_column(p, title):
    n = p["nozzles"]
    header = "\n".join(wrapped(
        "LAMMPS side of %s, coupled to bubbly-flow (its case file): %d nozzles (%d x %d) %s mm "
        "apart centred at the bottom release %s mm air bubbles at a superficial gas velocity of %s "
        "cm/s; bubbles are removed at the %s." % (title, n * n, n, n, txt(1e3 * p["pitch"]), txt(1e3 * p["d"]),
                                                txt(1e2 * p["vs"]),
                                                "top (the sides are periodic)" if p["periodic"] else "free surface")))
    return header + """
# Made by scripts/bubbly new-column (the command is in the case file's header); the grid is the
# case file's alone, so one in.column serves the column at every resolution.
# The time steps and the run's length are the case file's: fix bubble/couple takes dt_flow / N_i
# as the timestep and sets bubbly_end (the last step) and bubbly_progress (the steps between the
# flow's progress lines, where the thermo rows go so that the two logs line up).
# Knobs (-var NAME VALUE):
#   vs       superficial gas velocity, m/s                               default %(vs)s
#   e        bubble-bubble restitution                                   default 1.0
#   seed     random seed (DSMC, sparger phases and jitter)               default 2020
#   swarm    the swarm drag's gas fraction: yes (the other bubbles') or local (the grid's at
#            the bubble, its own included; particles/doc/fix_bubble_forces.md)  default yes
#   resume   1: continue from the newest complete coupled checkpoint pair in 'checkpoints'
#            (written at the case's output.checkpoint_every, LAMMPS's half through fix
#            bubble/couple), with bubbly-flow --restart latest; 0: a fresh start   default 0
#   checkpoints  the case's output.directory (where the pair is)                  default out
#   dump     1: write the final bubbles, sorted by id, to column.bubbles       default 0
#   warm     a warm start: a fresh run begins with bubbles at this gas fraction (in vertical
#            rows a = (V_b / warm)^(1/3) apart, each row a apart from the next and shifted in
#            height by one of 16 steps of a / 16, each bubble moved at random by less than half
#            the gap: none overlap, and no layer reaches the top at once) from the sparger's
#            release zone up to the removal height (so the top removes gas from the first step,
#            as in a developed column), rising at warm_velocity, the liquid at rest; pick it from
#            scripts/drift_flux.py (0 < warm <= 0.3)                            default 0 (none)
#   warm_velocity  the seeded bubbles' rise velocity, m/s: best the swarm slip at the gas
#            fraction warm (drift_flux.py prints it), so that the drag starts in balance
#                                                         default %(release)s (a lone bubble's)
#   tries    the sparger's candidate release points per bubble (fix bubble/inject tries)
#                                                                        default %(tries)s
#   overlap  the deepest overlap, as a fraction of the contact distance, that a bubble none of
#            whose candidates is clear may take (0: it stays owed and is tried again at the next
#            batch). Above about 25 %% gas over the nozzles random insertion stops finding room
#            (random sequential addition jams at 38 %%): a dense swarm needs more tries and an
#            overlap such as the 5 %% the collisions leave in the bulk
#            (particles/doc/fix_bubble_inject.md)                              default %(overlap)s
#   push     a nozzle owing this many bubbles places one per batch however crowded its release
#            zone (fix bubble/inject push; 0: never): under a downflow the swarm over some nozzles
#            can be denser than tries and overlap fill, and the gas asked for goes in anyway
#                                                                        default 0
#   integrator  the bubbles' equation of motion: euler (explicit), implicit (Euler with the drag
#            implicit: stable whatever the slip; explicit Euler's drag runs away above a slip of
#            ~3 m/s in a 30 %% swarm at a 0.5 ms bubble step) or rk4
#            (particles/doc/fix_bubble_forces.md)                              default %(integrator)s
#   grow     a new bubble's gas enters the grid over this time after its batch (s; fix
#            bubble/couple grow), as the liquid makes room for a bubble forming at its nozzle: 0
#            puts it there within the flow step of its batch, which at a short flow step and a
#            dense sparger shakes the liquid from step to step (cases/periodic-swarm/README.md,
#            "The flow-step alternation")                                        default 0
#   balance  how LAMMPS shares the column among its ranks: brick (its regular grid, fixed),
#            shift (fix balance shift xyz: the brick's planes moved to even the bubbles) or rcb
#            (comm_style tiled + fix balance rcb: recursive bisection by bubbles) or
#            rcb_scopes (the same, each bubble weighted by its DSMC scope, 1 + n_Rs / %(scope_weight)s:
#            the dense plume costs more per bubble); the plume loads a fixed brick unevenly
#            (bench/balance.sh)                                                  default brick
#   balance_every  flow steps between re-balances (each re-maps the coupling)     default 10
#   plugin   path of bubblyplugin.so
variable plugin index ../../build/bubblyplugin.so
variable vs index %(vs)s
variable e index 1.0
variable seed index 2020
variable swarm index yes
variable resume index 0
variable checkpoints index out
variable dump index 0
variable warm index 0
variable warm_velocity index %(release)s
variable tries index %(tries)s
variable integrator index %(integrator)s
variable overlap index %(overlap)s
variable push index 0
variable grow index 0
variable balance index brick
variable balance_every index 10
plugin load ${plugin}
units si
atom_style sphere
atom_modify map array
boundary %(boundary)s
comm_modify vel yes
# read_restart's '*': the largest step found, the newest complete pair (coupler/checkpoint.h)
if "${resume} == 0" then "region column block 0 %(L)s 0 %(D)s 0 %(H)s" "create_box 1 column" &
  else "read_restart ${checkpoints}/checkpoint_*.lammps"
if "${resume} == 0 && ${warm} > 0" then &
  "variable warm_a equal (PI/6*%(d)s^3/${warm})^(1/3)" &
  "variable warm_jitter equal 0.49*(v_warm_a-%(d)s)" &
  "lattice custom ${warm_a} a1 4 0 0 a2 0 4 0 a3 0 0 1 %(warm_basis)s" &
  "region warm block %(d)s %(warm_x)s %(d)s %(warm_y)s %(warm_z0)s %(warm_z1)s units box" &
  "create_atoms 1 region warm" &
  "set group all diameter %(d)s" &
  "set group all density 1.0" &
  "displace_atoms all random ${warm_jitter} ${warm_jitter} ${warm_jitter} ${seed} units box" &
  "velocity all set 0 0 ${warm_velocity} units box"
# DSMC searching scope 3 d, Verlet shell 1 d (seed §3.3)
pair_style dsmc/bubble %(scope)s
pair_coeff * * ${e}
neighbor %(shell)s bin
neigh_modify every 1 delay 0 check yes
if "${balance} == rcb || ${balance} == rcb_scopes" then "comm_style tiled"
# the bubbles' birth times, for the growth of a new bubble's gas on the grid (grow > 0)
if "${grow} > 0" then "fix birth all property/atom d_bubbly_birth"
fix couple all bubble/couple grow ${grow}
# bubbles enter at the Tomiyama terminal velocity, at the first clear one of the candidates in a
# %(column_mm)s mm column above each nozzle, spread over a disc of half the pitch (a 2 mm disc could not take
# the gas: particles/doc/fix_bubble_inject.md); a batch every flow step
fix sparger all bubble/inject diameter %(d)s density 1.0 square %(n)d %(pitch)s %(cx)s %(cy)s %(z0)s &
    superficial ${vs} velocity 0 0 %(release)s jitter %(jitter)s column %(column)s tries ${tries} &
    overlap ${overlap} push ${push} every ${bubbly_substeps} &
    seed ${seed} remove_above %(remove)s
# the liquid's density, viscosity and gravity come from the case file ([fluid]) through the
# handshake; the surface tension only the bubbles need
fix forces all bubble/forces surface_tension %(sigma)s integrator ${integrator} swarm ${swarm} couple couple
fix walls all bubble/wall %(walls)s
fix dsmc all dsmc/bubble seed ${seed}
# a re-balance every balance_every flow steps, when the most loaded rank holds 5 %% more bubbles
# than the mean (fix bubble/couple re-maps the coupling after each change of the sub-domains);
# after the sparger, whose insertion checks the ghosts of the sub-domains as they are
# rcb_scopes counts the scopes at the end of a step (fix store/state) and weighs with that count:
# compute coord/atom builds a neighbour list, which inside fix balance's pre_exchange (atoms not
# yet moved to their sub-domains) crashes LAMMPS
if "${balance} == shift" then &
  "fix balance all balance $(v_balance_every*v_bubbly_substeps) 1.05 shift xyz 10 1.02" &
  elif "${balance} == rcb" &
  "fix balance all balance $(v_balance_every*v_bubbly_substeps) 1.05 rcb" &
  elif "${balance} == rcb_scopes" &
  "compute balance_scope all coord/atom cutoff %(scope)s" &
  "fix balance_scope all store/state $(v_balance_every*v_bubbly_substeps) c_balance_scope" &
  "variable balance_weight atom 1+f_balance_scope/%(scope_weight)s" &
  "fix balance all balance $(v_balance_every*v_bubbly_substeps) 1.05 rcb weight var balance_weight" &
  elif "${balance} != brick" &
  "print 'ERROR: in.column: balance must be brick, shift, rcb or rcb_scopes, not ${balance}'" &
  "fix balance all balance 1 1.05 ${balance}"
variable holdup equal f_couple[5]/(%(L)s*%(D)s*%(H)s)
# the bubbles' mean rise velocity, and the liquid's at them and their slip (f_forces[5], [6]):
# the residence-time budget of the post-processing; f_sparger[9]: insertions that overlapped,
# [10] those pushed in
compute rise all reduce ave vz
thermo_style custom step time atoms f_sparger[1] f_sparger[2] f_sparger[5] f_dsmc[1] v_holdup f_couple[5] f_couple[6] f_forces[3] c_rise f_forces[5] f_forces[6] f_sparger[9] f_sparger[10]
thermo_modify format float %%.15g flush yes
thermo ${bubbly_progress}
# a resumed run goes on to the same final step as an uninterrupted one
run ${bubbly_end} upto
if "${dump} == 1" then "write_dump all custom column.bubbles id x y z vx vy vz modify sort id format float %%.17g"
""" % dict(n=n, boundary="p p f" if p["periodic"] else "f f f", walls="zlo zhi" if p["periodic"] else "all",
           vs=num(p["vs"]), L=num(p["L"]), D=num(p["D"]),
           H=num(p["H"]), scope=num(p["scope"]), shell=num(p["shell"]), column_mm=txt(1e3 * p["column"]),
           d=num(p["d"]), pitch=num(p["pitch"]), cx=num(p["L"] / 2), cy=num(p["D"] / 2), z0=num(p["z0"]),
           release=num(p["release"]), jitter=num(p["jitter"]), column=num(p["column"]),
           remove=num(p["remove_above"]), sigma=num(SURFACE_TENSION),
           warm_basis=warm_basis(), scope_weight=SCOPE_WEIGHT,
           tries=p["tries"], overlap=num(p["overlap"]) if p["overlap"] else "0", integrator=p["integrator"],
           warm_x=num(p["L"] - p["d"]), warm_y=num(p["D"] - p["d"]), warm_z0=num(p["z0"] + p["column"]),
           warm_z1=num(p["remove_above"]))


def write(directory, p, title, command, post, run, case_name="case.toml", force=False):
    """writes DIRECTORY/case_name and DIRECTORY/in.column; returns their paths"""
    os.makedirs(directory, exist_ok=True)
    files = {case_name: case_toml(p, title, command, post, run), "in.column": in_column(p, title)}
    written = []
    for name, text in files.items():
        path = os.path.join(directory, name)
        if os.path.exists(path) and not force:
            if open(path).read() != text:
                raise FileExistsError("%s exists and differs; --force replaces it" % path)
        with open(path + ".part", "w") as f:
            f.write(text)
        os.replace(path + ".part", path)
        written.append(path)
    return written
