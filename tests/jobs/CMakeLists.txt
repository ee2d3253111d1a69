# The job layer below the command line: planning a batch (finding inputs, naming outputs,
# shards, manifests, collisions).
voiceface_test(jobs_tests batch_plan_test.cpp LIBS voiceface::jobs)
