#!/usr/bin/env python3
"""Truth design of the wheat-flour reduced-model card (issue #5): writes wheat_flour_design.csv.

Run once per design stage; the CSV is committed and read by make_truth_wheat_flour.sh (so the held-out points are
fixed before any fit). Factors: the campaign's seven contact parameters (models/campaigns/wheat_flour_study.toml)
spanning their ALLOWED ranges (the campaign's steepest ascent leaves the screening box), at 100 r/min unless stated.
Rows are in run (priority) order. Columns: run, role (fit|holdout), stage, rpm, seed, duration_s (empty: the case
card's), then the seven DEM card keys.

Stage 1 (2026-12-13, rows 1-19 run):
  * a 12-run Plackett-Burman design (Plackett & Burman, Biometrika 33 (1946) 305, N = 12 generator row) on the
    corners of the allowed box: main effects (pb01, pb02 at the case card's 1.5 s, the rest at 1.0 s);
  * the allowed box's centre and the screening box's centre (the campaign's starting point);
  * 5 points drawn uniformly inside the allowed box and 60-140 r/min (seeded Mersenne twister, seed 20261213),
    held out of the first fit. Their results have been seen (one of them, row 19, missed 3 %): from stage 2 on
    they are FIT rows (role fit; names kept so the runs map onto their records).

Stage 2 (2026-12-14, chosen before any new fit; the stage-1 analysis showed the wall friction mu_pw carrying ~90 %
of the effect and interacting with the wall rolling friction mu_r,pw, the internal friction mu_pp and the surface
energy gamma: at mu_pw = 1 the PB12 half-differences are mu_r,pw -0.072, mu_pp -0.060, gamma +0.044 in eta,
at mu_pw = 0.2 +0.019, -0.039, +0.020):
  * a 2^4 full factorial in mu_pw, mu_r,pw, mu_pp, gamma at the allowed box's corners, the other three factors
    (e_pp, mu_r,pp, e_pw) at the allowed centre: every two-factor interaction among the four unaliased
    (Montgomery, Design and Analysis of Experiments, 8th ed., ch. 6). Run order: the resolution-IV half fraction
    gamma = +mu_pw mu_r,pw mu_pp first (its two-factor interactions aliased in pairs, but complete as a design
    with the PB12 rows), then the other half (gamma = -mu_pw mu_r,pw mu_pp);
  * axial (face-centred) points of mu_pw (0.2 and 1.0, everything else at the centre): with the centre they
    separate the curvature in mu_pw from the other factors' squares (aliased with each other on PB corners);
  * 5 NEW held-out points drawn uniformly inside the allowed box and 60-140 r/min (seed 20261214), never used in
    a fit;
  * stage-1's unrun rows last (seed replicate of the centre, the PB corners pb01/pb02 at 60/140 r/min, the speed
    line at the centre): the stage-1 held-out points at 69-126 r/min were predicted within 0.6 % by a
    speed-independent eta (rows 15-18), so the speed line is the least informative use of the time.
The closure of the stage-2 fit is fixed here, before any new run: eta affine in the seven factors + mu_pw^2 + the
two-factor interactions among {mu_pw, mu_r,pw, mu_pp, gamma} that the run rows resolve (all six when the full 2^4
has been run, otherwise the three mu_pw x (mu_r,pw, mu_pp, gamma): mu_pw carries ~90 % of the effect, and the half
fraction aliases each of them only with an interaction of two weaker factors); no speed term. The stage-2 fit rows
are every run row except the stage-2 holdout rows (the stage-1 draws included).

Stage 2 outcome (2026-12-19, all 49 rows run): the fixed closure misses the stage-2 held-out rows 30-34 by +5.85,
+4.80, +2.43, +4.83, -3.78 % (docs/reduced-model.md, "Stage 2"). A stage 3 would add mu_pw at coded +-0.5 (crossed
with a half fraction of mu_r,pw, mu_pp, gamma) and new held-out points, with a closure that can bend in mu_pw.
"""
import csv
import os
import random

FACTORS = [  # campaign name, DEM card key, allowed min, allowed max, screening low, screening high
    ("pp_restitution", "particle_particle.restitution", 0.15, 0.55, 0.15, 0.3),
    ("pp_static_friction", "particle_particle.friction", 0.2, 0.8, 0.2, 0.4),
    ("pp_rolling_friction", "particle_particle.rolling_friction", 0.05, 0.25, 0.05, 0.1),
    ("pw_restitution", "particle_wall.restitution", 0.15, 0.55, 0.15, 0.3),
    ("pw_static_friction", "particle_wall.friction", 0.2, 1.0, 0.2, 0.4),
    ("pw_rolling_friction", "particle_wall.rolling_friction", 0.1, 0.8, 0.1, 0.2),
    ("jkr_surface_energy", "particle_particle.surface_energy_j_m2", 0.1, 0.5, 0.1, 0.5),
]
PB12_ROW = [+1, +1, -1, +1, +1, +1, -1, -1, -1, +1, -1]
# factor indices of the stage-2 factorial: mu_pw, mu_r,pw, mu_pp, gamma
FACTORIAL = [4, 5, 1, 6]


def actual(coded):
    return [lo + (c + 1) / 2 * (hi - lo) for c, (_, _, lo, hi, _, _) in zip(coded, FACTORS)]


def uniform_points(seed, count):
    rng = random.Random(seed)
    points = []
    for _ in range(count):
        x = [round(rng.uniform(lo, hi), 3) for (_, _, lo, hi, _, _) in FACTORS]
        rpm = round(rng.uniform(60, 140))
        points.append((rpm, x))
    return points


def main():
    rows = []  # name, role, stage, rpm, seed, duration_s, x
    pb = [PB12_ROW[-i:] + PB12_ROW[:-i] for i in range(11)] + [[-1] * 11]
    for i, r in enumerate(pb):
        rows.append(("pb%02d" % (i + 1), "fit", 1, 100, 1, "" if i < 2 else "1.0", actual(r[:7])))
    centre = actual([0] * 7)
    rows.append(("centre", "fit", 1, 100, 1, "1.0", centre))
    rows.append(("screen_centre", "fit", 1, 100, 1, "1.0", [(lo + hi) / 2 for (_, _, _, _, lo, hi) in FACTORS]))
    for k, (rpm, x) in enumerate(uniform_points(20261213, 5)):
        rows.append(("holdout%d" % (k + 1), "fit", 1, rpm, 1, "1.0", x))

    # stage 2: the 2^4 factorial (standard order within each half), its two half fractions in turn
    corners = []
    for i in range(16):
        c = [(+1 if (i >> b) & 1 else -1) for b in range(4)]
        corners.append(c)
    half_plus = [c for c in corners if c[3] == c[0] * c[1] * c[2]]
    half_minus = [c for c in corners if c[3] != c[0] * c[1] * c[2]]
    for k, c in enumerate(half_plus + half_minus):
        coded = [0] * 7
        for j, level in zip(FACTORIAL, c):
            coded[j] = level
        rows.append(("f4_%02d" % (k + 1), "fit", 2, 100, 1, "1.0", actual(coded)))
        if k == len(half_plus) - 1:
            for level, tag in ((-1, "lo"), (+1, "hi")):
                coded = [0] * 7
                coded[4] = level
                rows.append(("axial_pw_%s" % tag, "fit", 2, 100, 1, "1.0", actual(coded)))
            for k2, (rpm, x) in enumerate(uniform_points(20261214, 5)):
                rows.append(("holdout_b%d" % (k2 + 1), "holdout", 2, rpm, 1, "1.0", x))
    # stage-1's unrun rows
    rows.append(("centre_seed2", "fit", 2, 100, 2, "1.0", centre))
    rows.append(("pb01_r60", "fit", 2, 60, 1, "1.0", actual(pb[0][:7])))
    rows.append(("pb02_r140", "fit", 2, 140, 1, "1.0", actual(pb[1][:7])))
    for rpm in (60, 140, 80, 120):
        rows.append(("centre_r%d" % rpm, "fit", 2, rpm, 1, "1.0", centre))

    out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "wheat_flour_design.csv")
    with open(out, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["run", "role", "stage", "rpm", "seed", "duration_s"] + [k for (_, k, _, _, _, _) in FACTORS])
        for name, role, stage, rpm, seed, duration, x in rows:
            w.writerow([name, role, stage, rpm, seed, duration] + ["%.6g" % v for v in x])
    print(out, len(rows), "runs")


if __name__ == "__main__":
    main()
