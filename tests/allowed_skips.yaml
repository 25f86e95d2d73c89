# The skips CI allows (.ci/run and .ci/run-slow pass --strict-skips: tests/conftest.py fails the
# session on any skip or xfail whose reason matches none of these). Each key is a regular
# expression searched in the skip's reason; the value says why that skip is not a hole.
# Keep it short (under 10 entries): CI installs everything the suite needs
# (.ci/setup: a C compiler, libtbb12, valgrind for the slow run, the test extra from PyPI).
{}
