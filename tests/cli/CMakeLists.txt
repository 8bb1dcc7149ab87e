# Command-line behaviour common to every verb: help, version, unknown verbs and options.
add_test(NAME cli.root COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/root_cli.sh $<TARGET_FILE:fluidize>)
set_tests_properties(cli.root PROPERTIES LABELS "unit;cli")
