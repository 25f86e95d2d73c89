"""quadtrack's co-simulation master: config -> resolved system -> algorithm -> observers."""
