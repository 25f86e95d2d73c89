"""FMI slaves: archives, types, FMI 2.0/3.0 instances, in-process models."""
