# Reliability checks (docs/reliability.md): a threaded screw slice that must match the serial run bit for bit (the
# ThreadSanitizer target of .ci/tsan-dem), and kill-and-resume of `auger dem run` (SIGKILL at seeded moments).
auger_add_test(reliability_test_threaded_screw SOURCES test_threaded_screw.cpp DEPS auger::dem LABELS validation)
