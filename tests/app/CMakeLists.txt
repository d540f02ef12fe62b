poise_add_test(NAME test_command_line LABEL app SOURCES test_command_line.cpp LIBS poise_app)
