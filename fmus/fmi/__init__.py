"""The FMI machinery: the adapters, the model description, the build."""
