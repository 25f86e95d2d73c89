"""The rendered camera image and the detector that finds the target in it."""
