# Command-line behaviour common to every verb: help, version, unknown verbs and options.
add_test(NAME cli.root COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/root_cli.sh $<TARGET_FILE:fluidize> ${PROJECT_VERSION})
set_tests_properties(cli.root PROPERTIES LABELS "unit;cli")

# The README's worked example, run as written on the smoke scenarios (DESIGN: literate examples
# whose sample runs CI executes).
add_test(NAME cli.readme_example
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/readme_example.py
                 $<TARGET_FILE:fluidize> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.readme_example PROPERTIES LABELS "smoke;cli" TIMEOUT 300)

# Scenario composition and the figure scripts through the command line: --set of an unknown key,
# an extends cycle, the merged scenario in summary.json, figures without a shell (an --out folder
# named like a shell command), a failed figure script reported.
add_test(NAME cli.scenario_and_plots
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scenario_and_plots.py
                 $<TARGET_FILE:fluidize> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/scenario_and_plots)
set_tests_properties(cli.scenario_and_plots PROPERTIES LABELS "smoke;cli" TIMEOUT 300)

# Bad input on every verb (issue 16): the issue's list one by one and every scenario key out of
# range; each must exit 2 with one message naming file/option, key and value, and write nothing.
# Prints the counts (tried / refused cleanly / other).
add_test(NAME cli.bad_inputs
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/bad_inputs.py
                 $<TARGET_FILE:fluidize> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/bad_inputs)
set_tests_properties(cli.bad_inputs PROPERTIES LABELS "unit;cli" TIMEOUT 600)

# Results independent of the thread count, bit for bit: smoke deposit and inject with 1 and 2
# threads (issue 16).
add_test(NAME cli.thread_independence
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/thread_independence.py
                 $<TARGET_FILE:fluidize> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/thread_independence)
set_tests_properties(cli.thread_independence PROPERTIES LABELS "smoke;cli" TIMEOUT 600)

# Run folders and signals of inject: complete marker, refusal of a non-empty --out, --force,
# stale temporaries, SIGTERM/SIGINT at random moments, kill -9 (issue 16).
add_test(NAME cli.interrupt
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/interrupt.py
                 $<TARGET_FILE:fluidize> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/interrupt)
set_tests_properties(cli.interrupt PROPERTIES LABELS "smoke;cli" TIMEOUT 900)

# Checkpoints and --resume of inject: kill -9 at random moments and SIGTERM then resume, compared
# bit for bit with an uninterrupted run; corrupt checkpoints and another scenario refused (issue 16).
add_test(NAME cli.resume
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/resume.py
                 $<TARGET_FILE:fluidize> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/resume)
set_tests_properties(cli.resume PROPERTIES LABELS "smoke;cli" TIMEOUT 900)

# Every figure script answers --help (exit 0, its usage).
add_test(NAME cli.plot_help COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/plot_help.sh /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/plot)
set_tests_properties(cli.plot_help PROPERTIES LABELS "unit;cli" TIMEOUT 300)

# SIGTERM during the start-up of inject (reading, triangulation, calibration: before the first
# step): exit 128 + 15, no run file, no temporary (issue 16).
add_test(NAME cli.startup_signal
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/startup_signal.py
                 $<TARGET_FILE:fluidize> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/startup_signal)
set_tests_properties(cli.startup_signal PROPERTIES LABELS "smoke;cli" TIMEOUT 600)

# A layer one sphere thick (4 coplanar spheres) in permeability: no bulk fit, said so (null, a
# note), --band-check refused naming the file (issue 16).
add_test(NAME cli.thin_layer
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/thin_layer.py
                 $<TARGET_FILE:fluidize> ${CMAKE_CURRENT_BINARY_DIR}/thin_layer)
set_tests_properties(cli.thin_layer PROPERTIES LABELS "unit;cli" TIMEOUT 300)

# The column dictionary in docs/outputs.md is the code's (`fluidize columns`), and the committed
# study tables' headers are documented there.
add_test(NAME cli.columns_doc
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/columns_doc.py $<TARGET_FILE:fluidize> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.columns_doc PROPERTIES LABELS "unit;cli" TIMEOUT 60)

# tools/rename_columns.py brings the old headers onto exactly the dictionary.
add_test(NAME cli.rename_columns
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/rename_columns_check.py $<TARGET_FILE:fluidize>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/rename_columns)
set_tests_properties(cli.rename_columns PROPERTIES LABELS "unit;cli" TIMEOUT 60)
# bench/scale/tile.py (issue 14's 20k-100k layers) is an exact periodic copy: the smoke packing
# tiled 2 x 2 keeps the porosity, the largest overlap and K (1e-9), with 4 x the pore cells.
add_test(NAME cli.scale_tile
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scale_tile.py
                 $<TARGET_FILE:fluidize> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/scale_tile)
set_tests_properties(cli.scale_tile PROPERTIES LABELS "unit;cli" TIMEOUT 300)
