# Closed-form contact validations of the DEM engine (Hertz impact, restitution damping, JKR sticking,
# integrator order). Sources are cited in each test.
auger_add_test_dir(demval DEPS auger::dem auger::io LABELS validation)
