"""The execution: algorithms, the tick loop, signals, manipulators, observers."""
