# Discrepancy analysis: 50-seed scans of planted mechanisms (selection rate, 95 % CI coverage, LOO gain, false
# positives), the figures quoted in docs/discrepancy.md.
auger_add_test_dir(discval DEPS auger::calib LABELS validation)
# Issue 28: verdict rates over >= 100 seeds per case of the independent generators (minutes): label slow.
auger_add_test(discval_slow_verdict_rates SOURCES slow_verdict_rates.cpp DEPS auger::calib LABELS slow TIMEOUT 3600)
