# The symbolic layer alone (standard library only).
uamp_add_test(symbolic_test SOURCES symbolic_test.cpp LIBS uamp::symbolic LABELS symbolic)
