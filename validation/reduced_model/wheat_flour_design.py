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

Stage 3 (2026-12-19, chosen before any stage-3 run; all 49 earlier rows have been seen and are fit rows from here on).
Seed replicates run to decide it (not design rows: /work scratch, reported in docs/reduced-model.md "Stage 3"):
the PB corner pb05 (mu_pw = 1, mu_r,pw = 0.8) at seeds 1, 2, 3 gives eta 0.599, 0.582, 0.581 and the factorial
corner f4_02 (the same mu_pw, mu_r,pw, mu_pp, gamma, the other three at the centre) 0.521, 0.528: seed-to-seed noise
is ~1.5 % of eta, but e_pp, mu_r,pp and e_pw, which no earlier row crosses with mu_pw, move eta by ~11 % at mu_pw = 1
(and by < 1 % at mu_pw = 0.2: rows 3, 6, 25). The speed line at the centre is flat, but at mu_pw = 1 eta rises with
speed (rows 44, 38: 60 -> 100 r/min +3.5 %; rows 27, 45: 100 -> 140 r/min +5.3 %). So:
  * a 2^3 full factorial in e_pp, mu_r,pp, e_pw at mu_pw = +1 (mu_pp, mu_r,pw, gamma at the centre): mu_pw x each;
  * mu_pw at coded -0.5 and +0.5 (0.4 and 0.8), each crossed with the half fraction gamma = mu_r,pw mu_pp of
    mu_r,pw, mu_pp, gamma: bends eta(mu_pw) between the earlier levels -1, 0, +1 (a cubic needs a fourth level);
  * mu_pw = +1 and -1 (the rest at the centre) at 60 and 140 r/min: speed x mu_pw;
  * 6 NEW held-out points drawn uniformly inside the allowed box and 60-140 r/min (seed 20261219), 2.0 s each (the
    1.0 s runs' 95 % CIs are up to 2.4 %; 2 s roughly halves the batch variance), never used in a fit.
The closure of the stage-3 fit is fixed here, before any stage-3 run: eta affine in the seven factors and in speed,
+ mu_pw^2 + mu_pw^3 + mu_pw x each of the six other factors + the three two-factor interactions among mu_r,pw,
mu_pp, gamma + speed x mu_pw (21 coefficients). Fit rows: every run row except the stage-3 holdout rows.

Stage 3 outcome (2026-12-19, all 75 rows run): the fixed closure predicts the stage-3 held-out rows 70-75 with
errors -2.88, -1.01, +2.54, +2.47, -0.09, -0.63 % (max 2.88 %, within the issue's 3 %; docs/reduced-model.md,
"Stage 3").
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
                rows.append(("holdout_b%d" % (k2 + 1), "fit", 2, rpm, 1, "1.0", x))  # held out of stage 2 only
    # stage-1's unrun rows
    rows.append(("centre_seed2", "fit", 2, 100, 2, "1.0", centre))
    rows.append(("pb01_r60", "fit", 2, 60, 1, "1.0", actual(pb[0][:7])))
    rows.append(("pb02_r140", "fit", 2, 140, 1, "1.0", actual(pb[1][:7])))
    for rpm in (60, 140, 80, 120):
        rows.append(("centre_r%d" % rpm, "fit", 2, rpm, 1, "1.0", centre))

    # stage 3 (see the docstring): weak factors x mu_pw, mu_pw at +-0.5, speed x mu_pw, then the held-out draws
    E_PP, MU_R_PP, E_PW, MU_PW, MU_R_PW, MU_PP, GAMMA = 0, 2, 3, 4, 5, 1, 6
    k = 0
    for i in range(8):
        coded = [0] * 7
        coded[MU_PW] = +1
        for b, j in enumerate((E_PP, MU_R_PP, E_PW)):
            coded[j] = +1 if (i >> b) & 1 else -1
        k += 1
        rows.append(("w3_%02d" % k, "fit", 3, 100, 1, "1.0", actual(coded)))
    k = 0
    for level in (-0.5, +0.5):
        for i in range(4):
            a, b = (+1 if i & 1 else -1), (+1 if i & 2 else -1)
            coded = [0] * 7
            coded[MU_PW], coded[MU_R_PW], coded[MU_PP], coded[GAMMA] = level, a, b, a * b
            k += 1
            rows.append(("m3_%02d" % k, "fit", 3, 100, 1, "1.0", actual(coded)))
    for level, tag in ((+1, "hi"), (-1, "lo")):
        for rpm in (60, 140):
            coded = [0] * 7
            coded[MU_PW] = level
            rows.append(("s3_pw%s_r%d" % (tag, rpm), "fit", 3, rpm, 1, "1.0", actual(coded)))
    for k3, (rpm, x) in enumerate(uniform_points(20261219, 6)):
        rows.append(("holdout_c%d" % (k3 + 1), "holdout", 3, rpm, 1, "2.0", x))

    out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "wheat_flour_design.csv")
    with open(out, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["run", "role", "stage", "rpm", "seed", "duration_s"] + [k for (_, k, _, _, _, _) in FACTORS])
        for name, role, stage, rpm, seed, duration, x in rows:
            w.writerow([name, role, stage, rpm, seed, duration] + ["%.6g" % v for v in x])
    print(out, len(rows), "runs")


if __name__ == "__main__":
    main()
