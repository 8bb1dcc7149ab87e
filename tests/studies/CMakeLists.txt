# The study workflow (studies/Snakefile, Snakemake) on its smoke configuration: the figures and
# the report, a kill and resume, and the same sweep through a single-node Slurm started by the
# test (skipped, with the reason printed, where Slurm cannot be started).
foreach(mode run resume slurm)
  add_test(NAME studies.workflow_${mode}
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/workflow.py ${mode} $<TARGET_FILE:fluidize>
                   ${PROJECT_BINARY_DIR}/tests/studies/out/${mode})
  set_tests_properties(studies.workflow_${mode} PROPERTIES LABELS "smoke;studies" TIMEOUT 900
                       SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
endforeach()
