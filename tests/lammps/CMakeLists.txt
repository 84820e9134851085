# Unit tests of the LAMMPS building blocks: the parameter map, the impact input writer and reader, the runner's
# error handling (a fake lmp; no LAMMPS needed). The runs on LAMMPS itself are in validation/lammps.
auger_add_test_dir(lammps DEPS auger::lammps auger::dem auger::core)
