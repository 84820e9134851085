# Campaigns under mpirun: 2 ranks give the local run's campaign.json; a rank that dies leaves a resumable cache.
# The full `auger study` default run (about 20 minutes) is the slow-labelled check.
auger_add_test_dir(campaign_mpi DEPS auger::pipeline LABELS validation)
auger_add_test(campaign_study_default SOURCES study_default.cpp DEPS auger::pipeline LABELS slow TIMEOUT 3600)
