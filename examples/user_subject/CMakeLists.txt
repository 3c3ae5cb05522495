# Worked example: registering your own library as a quatcheck subject.
# textbook_quat.hpp is the "library"; example_subject.cpp is its adapter.
quatcheck_add_subject(make_subject_example_float SOURCES example_subject.cpp)
