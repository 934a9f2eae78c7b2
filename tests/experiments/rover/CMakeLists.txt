# Tests of the rover analysis (signals, metrics, CSV) on hand-made records of the paper's system.
octane_add_test(test_experiments_rover SOURCES rover_analysis_test.cpp LIBS octane_experiments)
