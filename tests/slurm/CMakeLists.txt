# A real one-node Slurm cluster (Debian's slurm-wlm and munge), brought up by the test as
# root in a temporary directory, runs examples/slurm/voiceface-array.sbatch as a job
# array with the real `voiceface batch`. It uses both cores, so it runs alone; its own
# waits are bounded well inside TIMEOUT, so that its cleanup (which stops the daemons it
# started) always runs.
add_test(NAME Slurm.ArrayBatch
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_array_test.sh $<TARGET_FILE:voiceface>)
set_tests_properties(Slurm.ArrayBatch PROPERTIES TIMEOUT 900 RUN_SERIAL TRUE LABELS slurm)
