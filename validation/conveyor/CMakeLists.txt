# Conveyor DEM validations: closed-form transport of a periodic slice (label validation) and the packing-fraction
# fill-and-scrape test against cup size and the full conveyor over 20.5 revolutions (label slow, minutes).
auger_add_test_dir(conval DEPS auger::pipeline LABELS validation)
auger_add_test(conval_slow_packing_extrapolation SOURCES slow_packing_extrapolation.cpp DEPS auger::pipeline
               LABELS slow TIMEOUT 3600)
auger_add_test(conval_slow_full_conveyor_ten_revolutions SOURCES slow_full_conveyor_ten_revolutions.cpp
               DEPS auger::pipeline LABELS slow TIMEOUT 5400)
