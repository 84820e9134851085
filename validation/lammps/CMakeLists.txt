# The parameter map checked on LAMMPS itself (the `lmp` executable, Debian package lammps): restitution, contact
# duration, overlap, JKR pull-off and capture, gross sliding, each against auger's engine or a closed form. Each
# test takes seconds and skips (GTEST_SKIP) only when lmp is not installed. See docs/lammps.md.
auger_add_test_dir(lmpval DEPS auger::lammps auger::dem auger::core LABELS validation)
